cmake_minimum_required(VERSION 3.10)
project(rosstuhl_gui)

find_package(catkin REQUIRED COMPONENTS rospy actionlib std_msgs rosstuhl_nav)

catkin_python_setup()

catkin_package(CATKIN_DEPENDS rospy actionlib std_msgs rosstuhl_nav)
