<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rosstuhl_gui</name>
  <version>0.1.0</version>
  <description>User-facing remotes of the ROSStuhl route-following server: Remote base class, interactive CLI, UDP proxy and the Kivy touch GUI.</description>
  <maintainer email="rosstuhl@example.org">ROSStuhl developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>rospy</depend>
  <depend>actionlib</depend>
  <depend>std_msgs</depend>
  <depend>rosstuhl_nav</depend>
  <exec_depend>python3-kivy</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
