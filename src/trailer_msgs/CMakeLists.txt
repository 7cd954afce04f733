cmake_minimum_required(VERSION 3.10)
project(trailer_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs)

add_message_files(
  FILES
  CarTrailerState.msg
  RigRaw.msg
  RunInfo.msg
  SteeringCommand.msg
  VehicleState.msg
  YawMoment.msg
)
add_service_files(FILES SetState.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs)
