cmake_minimum_required(VERSION 3.10)
project(rosstuhl_sim)

# The simulator sits above every package that runs on the chair: it depends on them, none on it.
find_package(catkin REQUIRED COMPONENTS
  rospy std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs message_generation
  xenocan rosstuhl_base omnicam rosstuhl_nav rosstuhl_gui)

catkin_python_setup()

add_message_files(FILES SimStats.msg)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS
  rospy std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs message_runtime
  xenocan rosstuhl_base omnicam rosstuhl_nav rosstuhl_gui)

catkin_install_python(PROGRAMS
  nodes/sim_chair_node nodes/sim_camera_node nodes/sim_demo nodes/sim_memory nodes/suite nodes/latency_probe_node
  scripts/safety_table scripts/bad_inputs scripts/latency_bench scripts/route_network bench/sim_render_bench.py
  bench/closed_loop_bench.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
