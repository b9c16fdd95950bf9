<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rosstuhl_sim</name>
  <version>0.1.0</version>
  <description>The ROSStuhl simulator: a simulated Xeno chair with its CAN bus, encoder and GPS/IMU serial lines, a rendered omnidirectional camera in a generated world, scenarios, a scripted driver, the teach-and-repeat demo and the closed-loop tests. Nothing in it runs on the real chair.</description>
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
  <depend>xenocan</depend>
  <depend>rosstuhl_base</depend>
  <depend>omnicam</depend>
  <depend>rosstuhl_nav</depend>
  <depend>rosstuhl_gui</depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-can</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-moderngl</exec_depend>    <!-- the simulated camera's renderer (EGL) -->
  <exec_depend>python3-glcontext</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>  <!-- the demo's result.png -->
  <exec_depend>python3-tqdm</exec_depend>        <!-- progress of sim_memory -->
  <depend>rosstuhl_bringup</depend>   <!-- bringup_sim.test (chair.launch chair:=sim); the bad-input table reads its profiles -->
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-scipy</test_depend>       <!-- test_sim_world's nearest-neighbour check -->
</package>
