<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>xenocan</name>
  <version>0.1.0</version>
  <description>C++17 library for the CAN bus of the Otto Bock Xeno power wheelchair (Curtis enAble50 controller): frame transports (SocketCAN, UDP on loopback), the xeno protocol, Python bindings.</description>
  <maintainer email="rosstuhl@example.org">ROSStuhl developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>pybind11-dev</build_depend>
  <build_depend>python3-dev</build_depend>
  <exec_depend>python3-can</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
</package>
