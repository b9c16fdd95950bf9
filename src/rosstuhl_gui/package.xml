<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rosstuhl_gui</name>
  <version>0.1.0</version>
  <description>User-facing remotes of the ROSStuhl route-following server: the Remote interface and its ROS implementation, the command-line remote, the authenticated UDP proxy and its client, the Kivy touch GUI and the rviz route views.</description>
  <maintainer email="rosstuhl@example.org">ROSStuhl developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>rospy</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <depend>rosstuhl_nav</depend>
  <depend>rosstuhl_base</depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>python3-kivy</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>omnicam</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rviz</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
