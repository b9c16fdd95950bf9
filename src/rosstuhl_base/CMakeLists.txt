cmake_minimum_required(VERSION 3.7)
project(rosstuhl_base)

find_package(catkin REQUIRED COMPONENTS
  rospy std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs message_generation xenocan)

catkin_python_setup()

add_message_files(FILES XenoStatus.msg)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS
  rospy std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs message_runtime xenocan)

