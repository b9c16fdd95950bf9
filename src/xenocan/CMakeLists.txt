cmake_minimum_required(VERSION 3.7)
project(xenocan)

find_package(catkin REQUIRED)

catkin_python_setup()

catkin_package()
