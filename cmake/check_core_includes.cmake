# Fails when a trpo_core file includes a header other than the C++ standard
# library, Eigen, or trpo_core's own: the core must stay ROS-free (DESIGN.md).
file(GLOB_RECURSE files ${ROOT}/src/core/*.cpp ${ROOT}/include/trpo_ros/core/*.h)
foreach(f ${files})
  file(STRINGS ${f} lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line ${lines})
    if(line MATCHES "<(ros|tf2|sensor_msgs|std_msgs|std_srvs|urdf|mujoco)[/_.]"
       OR line MATCHES "\"(ros|tf2|sensor_msgs|std_msgs|urdf|mujoco)/")
      message(FATAL_ERROR "trpo_core must not depend on ROS or MuJoCo: ${f}: ${line}")
    endif()
    if(line MATCHES "[<\"]trpo_ros/" AND NOT line MATCHES "[<\"]trpo_ros/core/")
      message(FATAL_ERROR "trpo_core may include only trpo_ros/core headers: ${f}: ${line}")
    endif()
  endforeach()
endforeach()
