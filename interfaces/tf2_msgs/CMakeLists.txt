# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
# Built by `walking-mpc interfaces build` (walking_mpc/interfaces.py) when the ROS install has
# no tf2_msgs; type name and field are those of ROS 2 geometry2's tf2_msgs (only TFMessage).
cmake_minimum_required(VERSION 3.8)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
# The ROS wheels of PyPI export their targets with the include directory of the Python they
# were built with (/opt/python/...), absent elsewhere; CMake refuses imported targets naming a
# missing directory. Drop the directories that do not exist (a no-op on a ROS install).
get_property(_imported DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(_target IN LISTS _imported)
  get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
  if(_dirs)
    set(_kept)
    foreach(_dir IN LISTS _dirs)
      if(EXISTS "${_dir}" OR _dir MATCHES "\\$<")
        list(APPEND _kept "${_dir}")
      endif()
    endforeach()
    set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
  endif()
endforeach()

ament_package()
