cmake_minimum_required(VERSION 3.10)
project(trpo_ros)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# A portable build by default (any x86-64), as a catkin package is: a workspace or binary
# package built on one machine may run on a robot computer with another CPU. TRPO_NATIVE
# builds for the building machine's CPU (-march=native: AVX2/AVX-512 and FMA where it
# has them), where Eigen's vectorised kernels make the update several times faster
# (docs/results.md, `./trpo bench update`); `./trpo setup` turns it on for its own
# workspace. A native build runs only on CPUs like the one that built it, and its
# fixed-seed results differ from the portable build's in the last bits (FMA rounding).
option(TRPO_NATIVE "Build for this machine's CPU (-march=native)" OFF)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(TRPO_NATIVE)
  string(APPEND CMAKE_CXX_FLAGS_RELEASE " -march=native")
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # False positives of GCC 12 wherever Eigen's AVX-512 kernels are inlined: its headers
    # initialise with `__Y = __Y` (GCC bug 105593, fixed in 13), reported by
    # -W(maybe-)uninitialized, and -Warray-bounds takes the masked 512-bit loads of a
    # Vector2d or Vector3d for reads past its end. The portable build keeps all three.
    string(APPEND CMAKE_CXX_FLAGS_RELEASE " -Wno-maybe-uninitialized -Wno-uninitialized -Wno-array-bounds")
  endif()
endif()
# Two settings that keep the native build's results and ABI those of the code as written:
# - no contraction of a * b + c into FMA in scalar code: an expression rounds the same in
#   every build and at every place it is written (two code paths computing one formula
#   agree to the bit); Eigen's vectorised kernels still use FMA, through intrinsics;
# - Eigen's alignments fixed, whatever the CPU: heap blocks on 64 bytes, fixed-size
#   objects on 16 (Eigen derives both from the instruction set: 16 and 16 without AVX, 64
#   and 64 with AVX-512). An Eigen object allocated by code built without -march=native
#   (a downstream package) is then freed here and vice versa; with the two derived
#   values they disagree and the heap is corrupted. Exported to downstream packages by
#   cmake/trpo_ros-extras.cmake.in.
add_compile_options(-ffp-contract=off)
add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=64 EIGEN_MAX_STATIC_ALIGN_BYTES=16)
# Eigen's matrix products pack their blocks on the stack up to this size and on the heap
# beyond it. AVX-512's blocks at the batch sizes used exceed Eigen's 128 KB default, which
# would allocate in every product of the update's loops; 1 MB (of an 8 MB thread stack)
# keeps them on the stack. Arithmetic is unchanged.
add_compile_definitions(EIGEN_STACK_ALLOCATION_LIMIT=1048576)
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(catkin REQUIRED COMPONENTS
  roscpp tf2_ros sensor_msgs std_msgs std_srvs geometry_msgs visualization_msgs rosgraph_msgs
  nav_msgs message_generation actionlib actionlib_msgs diagnostic_updater diagnostic_msgs nodelet pluginlib)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
# Task files (config/tasks/*.yaml): Debian's libyaml-cpp-dev.
find_package(yaml-cpp REQUIRED)
# The CRC-32 of policy files and checkpoints: Debian's zlib1g-dev.
find_package(ZLIB REQUIRED)
# The tools' and benchmarks' command lines (src/tools/command_line.h).
find_package(Boost REQUIRED COMPONENTS program_options)

# Messages, services and actions: every file in msg/, srv/ and action/.
add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
add_action_files(DIRECTORY action)
generate_messages(DEPENDENCIES std_msgs sensor_msgs actionlib_msgs)

# trpo_core's public headers include Eigen (EIGEN3_INCLUDE_DIRS); MuJoCo stays inside
# trpo_sim's sources, so users of the headers need no MuJoCo include path.
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trpo_core trpo_sim trpo_ros_nodes
  CATKIN_DEPENDS roscpp tf2_ros sensor_msgs std_msgs std_srvs geometry_msgs visualization_msgs
                 rosgraph_msgs nav_msgs message_runtime actionlib actionlib_msgs diagnostic_updater
                 diagnostic_msgs nodelet
  DEPENDS EIGEN3
  CFG_EXTRAS trpo_ros-extras.cmake
)

# Sources are found by folder, one folder per layer (README "Layout"): adding a file needs
# no edit here.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS src/sim/*.cpp)
file(GLOB ROS_SOURCES CONFIGURE_DEPENDS src/ros/*.cpp)
file(GLOB NODE_SOURCES CONFIGURE_DEPENDS src/nodes/*_node.cpp)
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
file(GLOB TOOL_SOURCES CONFIGURE_DEPENDS src/tools/*.cpp)

# Layer 1: trpo_core, Eigen and the standard library. Its include path deliberately holds
# no ROS folder, and check_core_includes fails the build if a core file includes a header
# that cmake/check_core_includes.cmake does not allow.
add_library(trpo_core ${CORE_SOURCES})
target_include_directories(trpo_core PUBLIC include)
target_link_libraries(trpo_core PUBLIC Eigen3::Eigen PRIVATE ZLIB::ZLIB)
add_custom_target(check_core_includes ALL
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/cmake/check_core_includes.cmake
  COMMENT "Checking trpo_core's includes")
add_dependencies(trpo_core check_core_includes)

# Layer 2: trpo_sim, MuJoCo, no ROS.
if(SIM_SOURCES)
  add_library(trpo_sim ${SIM_SOURCES})
  target_include_directories(trpo_sim PUBLIC include)
  target_link_libraries(trpo_sim PUBLIC trpo_core mujoco::mujoco PRIVATE yaml-cpp)
  # Task names resolve to the built-in task files of this source tree by default.
  # The built-in task files: the install space's share/trpo_ros/config/tasks when the
  # running executable is installed (found relative to it), else this source tree's.
  target_compile_definitions(trpo_sim PRIVATE
    TRPO_TASK_DIRECTORY="${PROJECT_SOURCE_DIR}/config/tasks"
    TRPO_SHARE_FROM_BIN="../../${CATKIN_PACKAGE_SHARE_DESTINATION}")
endif()

# Layer 3: one class per node.
if(ROS_SOURCES)
  add_library(trpo_ros_nodes ${ROS_SOURCES})
  target_include_directories(trpo_ros_nodes PUBLIC include ${catkin_INCLUDE_DIRS})
  target_link_libraries(trpo_ros_nodes PUBLIC trpo_sim ${catkin_LIBRARIES})
  add_dependencies(trpo_ros_nodes ${PROJECT_NAME}_generate_messages_cpp)
endif()
foreach(src ${NODE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} trpo_ros_nodes)
  install(TARGETS ${name} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()

# Nodelets (src/nodelets/*.cpp): the same node classes as plugins of a nodelet manager,
# exported by nodelet_plugins.xml (package.xml).
file(GLOB NODELET_SOURCES CONFIGURE_DEPENDS src/nodelets/*.cpp)
add_library(trpo_ros_nodelets ${NODELET_SOURCES})
target_link_libraries(trpo_ros_nodelets trpo_ros_nodes)
install(TARGETS trpo_ros_nodelets
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# Benchmarks: bench/NAME.cpp becomes bench_NAME, run by `./trpo bench NAME`.
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_include_directories(bench_${name} PRIVATE ${catkin_INCLUDE_DIRS} src/tools)
  target_link_libraries(bench_${name} Boost::program_options)
  if(TARGET trpo_ros_nodes)
    target_link_libraries(bench_${name} trpo_ros_nodes)
  elseif(TARGET trpo_sim)
    target_link_libraries(bench_${name} trpo_sim)
  else()
    target_link_libraries(bench_${name} trpo_core)
  endif()
  target_compile_definitions(bench_${name} PRIVATE TRPO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# Tools: src/tools/NAME.cpp becomes NAME, ROS-free (e.g. trpo_experiment, run by `./trpo paper`).
foreach(src ${TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} trpo_sim Boost::program_options)
  target_compile_definitions(${name} PRIVATE TRPO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  install(TARGETS ${name} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()

# Install space: the libraries the nodes link, headers, the ./trpo train and deploy
# scripts (with their helper module), launch files, configs and models.
foreach(lib trpo_core trpo_sim trpo_ros_nodes)
  if(TARGET ${lib})
    install(TARGETS ${lib}
      ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
      LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
      RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
  endif()
endforeach()
install(DIRECTORY include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(DIRECTORY launch config urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
catkin_install_python(PROGRAMS scripts/train.py scripts/deploy.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES scripts/launch_process.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # urdfdom: test/sim/urdf_test reads the URDFs to compare them with the MuJoCo models.
  find_package(urdfdom REQUIRED)
  # test/core/*_test.cpp and test/sim/*_test.cpp: one gtest binary per file.
  file(GLOB CORE_TESTS CONFIGURE_DEPENDS test/core/*_test.cpp)
  file(GLOB SIM_TESTS CONFIGURE_DEPENDS test/sim/*_test.cpp)
  foreach(src ${CORE_TESTS} ${SIM_TESTS})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(${name} ${src})
    if(src IN_LIST SIM_TESTS)
      target_link_libraries(${name} trpo_sim urdfdom::urdfdom_model)
    else()
      target_link_libraries(${name} trpo_core)
    endif()
    target_compile_definitions(${name} PRIVATE TRPO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()

  # test/ros/NAME.test is a rostest; with test/ros/NAME.cpp beside it, that file is
  # its gtest test node.
  find_package(rostest REQUIRED)
  file(GLOB ROS_TESTS CONFIGURE_DEPENDS test/ros/*.test)
  foreach(launch ${ROS_TESTS})
    get_filename_component(name ${launch} NAME_WE)
    if(EXISTS ${PROJECT_SOURCE_DIR}/test/ros/${name}.cpp)
      add_rostest_gtest(${name}_rostest ${launch} test/ros/${name}.cpp)
      target_link_libraries(${name}_rostest trpo_ros_nodes)
      target_compile_definitions(${name}_rostest PRIVATE TRPO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    else()
      add_rostest(${launch})
    endif()
  endforeach()
endif()
