<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>omnicam</name>
  <version>0.1.0</version>
  <description>Omnidirectional camera models, image representation pipeline and the Visual Compass Algorithm (C++17 with Python bindings), camera nodes and the offline toolbox.</description>
  <maintainer email="rosstuhl@example.org">ROSStuhl developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <build_depend>pybind11-dev</build_depend>
  <build_depend>python3-dev</build_depend>
  <depend>rospy</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <exec_depend>rosstuhl_base</exec_depend>   <!-- node_params: the two nodes' parameters -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>message_filters</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-skimage</exec_depend>     <!-- omnicam bench compares its LBP with scikit-image's -->
  <exec_depend>python3-h5py</exec_depend>        <!-- omnicam.evaluation results -->
  <exec_depend>python3-matplotlib</exec_depend>  <!-- omnicam.evaluation plots -->
  <exec_depend>python3-tqdm</exec_depend>        <!-- omnicam.evaluation progress -->
  <exec_depend>python3-distributed</exec_depend> <!-- optional Dask scheduler of omnicam.evaluation -->
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
</package>
