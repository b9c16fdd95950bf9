cmake_minimum_required(VERSION 3.7)
project(omnicam)

find_package(catkin REQUIRED COMPONENTS rospy std_msgs sensor_msgs message_generation)

catkin_python_setup()

add_message_files(FILES OmniCameraInfo.msg)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS rospy std_msgs sensor_msgs message_runtime)
