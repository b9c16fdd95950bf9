cmake_minimum_required(VERSION 3.10)
project(rosstuhl_base)

find_package(catkin REQUIRED COMPONENTS
  rospy std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs message_generation dynamic_reconfigure xenocan)

catkin_python_setup()

add_message_files(FILES XenoStatus.msg SerialStats.msg GpsImuStats.msg PanelEvent.msg)
generate_messages(DEPENDENCIES std_msgs)

# Debian's libdynamic-reconfigure-config-init-mutex-dev has the cmake package.
generate_dynamic_reconfigure_options(cfg/VelocityController.cfg)

catkin_package(CATKIN_DEPENDS
  rospy std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs message_runtime dynamic_reconfigure xenocan)


catkin_install_python(PROGRAMS
  nodes/stop_multiplexer_node nodes/velocity_controller_node nodes/wheel_odometry_node
  nodes/xeno_interface_node nodes/teleop_key_node nodes/emergency_button_node
  nodes/gps_imu_node nodes/tune
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
