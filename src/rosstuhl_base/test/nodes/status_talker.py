#!/usr/bin/env python3
"""A tiny node for the workspace smoke test: publishes a fixed XenoStatus at 10 Hz.

It proves that a node of this workspace starts under rostest, that the
workspace's generated message classes import, and that a message crosses a
real topic.  The gear comes from the private param ``~gear`` so that the
test also proves that launch-file params arrive.
"""
import rospy
from rosstuhl_base.msg import XenoStatus


def main():
    rospy.init_node("status_talker")
    pub = rospy.Publisher("xeno/status", XenoStatus, queue_size=1)
    status = XenoStatus(gear=rospy.get_param("~gear", 2), battery_percentage=87,
                        battery_voltage=25.4, can_connected=True)
    rate = rospy.Rate(10)
    while not rospy.is_shutdown():
        status.header.stamp = rospy.Time.now()
        pub.publish(status)
        rate.sleep()


if __name__ == "__main__":
    main()
