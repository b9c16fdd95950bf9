cmake_minimum_required(VERSION 3.10)
project(rosstuhl_nav)

find_package(catkin REQUIRED COMPONENTS
  rospy rosbag actionlib actionlib_msgs std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs
  message_generation omnicam rosstuhl_base)

catkin_python_setup()

add_message_files(FILES MemorySegment.msg AlignerResult.msg MemoryIndex.msg MemoryLayout.msg
  Hypothesis.msg PlacesReached.msg LocalizationFailure.msg RecorderStatus.msg)
add_service_files(FILES Plan.srv AlignerWindow.srv StartRecording.srv StopRecording.srv MarkPlace.srv
  Index.srv LoadMemory.srv AlignerPicture.srv)
add_action_files(FILES FollowRoute.action)
generate_messages(DEPENDENCIES std_msgs actionlib_msgs geometry_msgs sensor_msgs)

catkin_package(CATKIN_DEPENDS
  rospy rosbag actionlib actionlib_msgs std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs
  message_runtime omnicam rosstuhl_base)

file(GLOB _nodes nodes/*)
if(_nodes)
  catkin_install_python(PROGRAMS ${_nodes} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
install(DIRECTORY launch config OPTIONAL DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
