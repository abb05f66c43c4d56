cmake_minimum_required(VERSION 3.16)
project(tf2_msgs)

# Only tf2_msgs/msg/TFMessage (what /tf and /tf_static carry), generated with the
# ROS 2 interface generators; see package.xml for why this package exists.
# With ROS 2 wheels in a virtual environment (no ROS install, nothing sourced) the
# generators' CMake code finds its type supports through the ament index of the
# environment's prefix; a sourced ROS install sets AMENT_PREFIX_PATH itself.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development NumPy)
if("$ENV{AMENT_PREFIX_PATH}" STREQUAL "")
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import sys; print(sys.prefix)"
                  OUTPUT_VARIABLE python_prefix OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(ENV{AMENT_PREFIX_PATH} "${python_prefix}")
endif()

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

# The PyPI wheels of the message packages export *__rosidl_generator_py targets whose
# include directories name the wheel-build machine's Python; point them at this Python
# and its NumPy, or the generated C extension does not compile here.
foreach(pkg geometry_msgs std_msgs builtin_interfaces)
  if(TARGET ${pkg}::${pkg}__rosidl_generator_py)
    set_target_properties(${pkg}::${pkg}__rosidl_generator_py PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${Python3_INCLUDE_DIRS};${Python3_NumPy_INCLUDE_DIRS}")
  endif()
endforeach()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES geometry_msgs)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
