<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rosstuhl_base</name>
  <version>0.1.0</version>
  <description>Base system of the ROSStuhl smart wheelchair: xeno interface, stop multiplexer, velocity controller, wheel odometry.</description>
  <maintainer email="rosstuhl@example.org">ROSStuhl developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>rospy</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <exec_depend>rosgraph_msgs</exec_depend>   <!-- /clock under /use_sim_time -->
  <depend>dynamic_reconfigure</depend>
  <depend>xenocan</depend>
  <exec_depend>python3-serial</exec_depend>
  <exec_depend>python3-nmea2</exec_depend>
  <exec_depend>python3-can</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>    <!-- tune chair:=NAME finds rosstuhl_bringup's profiles -->
  <exec_depend>python3-tf2-ros</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
