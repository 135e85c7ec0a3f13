cmake_minimum_required(VERSION 3.8)
project(swarm_topo_msgs)

# ---------------------------------------------------------------------------
# pip-only mode (no ROS install; ROS 2 Jazzy comes from PyPI wheels).
#
# Active when built by scikit-build-core (`pip install ./msg_defs`, which
# defines SKBUILD), or when no ROS environment is sourced
# (AMENT_PREFIX_PATH unset) and a pip-installed rosidl is importable.
# With a sourced ROS 2 install and colcon, none of this runs and the
# package is a standard ament_cmake interface package.
# ---------------------------------------------------------------------------
set(SWARM_TOPO_MSGS_PIP_MODE OFF)
if(DEFINED SKBUILD OR NOT DEFINED ENV{AMENT_PREFIX_PATH})
  if(NOT Python3_EXECUTABLE)
    if(Python_EXECUTABLE)
      set(Python3_EXECUTABLE "${Python_EXECUTABLE}")
    else()
      find_package(Python3 REQUIRED COMPONENTS Interpreter)
    endif()
  endif()
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c
      "import pathlib, rosidl_generator_py; print(pathlib.Path(rosidl_generator_py.__file__).resolve().parents[4].as_posix())"
    OUTPUT_VARIABLE _swarm_topo_ros_prefix
    OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE _swarm_topo_ros_prefix_rc
    ERROR_QUIET)
  if(_swarm_topo_ros_prefix_rc EQUAL 0 AND EXISTS "${_swarm_topo_ros_prefix}/share/rosidl_default_generators")
    set(SWARM_TOPO_MSGS_PIP_MODE ON)
    message(STATUS "swarm_topo_msgs: pip mode, ROS prefix ${_swarm_topo_ros_prefix}")
    list(APPEND CMAKE_PREFIX_PATH "${_swarm_topo_ros_prefix}")
    set(ENV{AMENT_PREFIX_PATH} "${_swarm_topo_ros_prefix}")
    set(BUILD_TESTING OFF)
  elseif(DEFINED SKBUILD)
    message(FATAL_ERROR "swarm_topo_msgs: built by pip but rosidl_generator_py is not importable by ${Python3_EXECUTABLE}")
  endif()
endif()

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/EncounterTag.msg"
  "msg/EncounterTagArray.msg"
  "msg/PersistenceInterval.msg"
  "msg/Barcode.msg"
  "msg/ControllerPhase.msg"
  "msg/SwarmStatus.msg"
  "msg/RecorderStatus.msg"
  DEPENDENCIES builtin_interfaces std_msgs
)

if(SWARM_TOPO_MSGS_PIP_MODE)
  # The PyPI wheels' CMake exports carry their builder's Python include dir
  # (/opt/python/...), which does not exist here; drop it.
  foreach(_pkg builtin_interfaces std_msgs service_msgs)
    set(_tgt "${_pkg}::${_pkg}__rosidl_generator_py")
    if(TARGET ${_tgt})
      get_target_property(_incs ${_tgt} INTERFACE_INCLUDE_DIRECTORIES)
      if(_incs)
        list(FILTER _incs EXCLUDE REGEX "^/opt/python/")
        set_target_properties(${_tgt} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_incs}")
      endif()
    endif()
  endforeach()
endif()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
