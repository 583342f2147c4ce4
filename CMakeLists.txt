cmake_minimum_required(VERSION 3.10)
project(trpo_ros)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Eigen's vectorised kernels are most of the update's speed; -march=native is not
# used so a build runs on any x86-64 host of a multi-machine training graph.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(catkin REQUIRED COMPONENTS
  roscpp tf2_ros sensor_msgs std_msgs std_srvs geometry_msgs urdf message_generation
  actionlib actionlib_msgs diagnostic_updater diagnostic_msgs nodelet pluginlib)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(urdfdom REQUIRED)

# Messages, services and actions: every file in msg/, srv/ and action/.
add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
add_action_files(DIRECTORY action)
generate_messages(DEPENDENCIES std_msgs sensor_msgs actionlib_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trpo_core trpo_sim trpo_ros_nodes
  CATKIN_DEPENDS roscpp tf2_ros sensor_msgs std_msgs std_srvs geometry_msgs message_runtime
                 actionlib actionlib_msgs diagnostic_updater diagnostic_msgs nodelet
)

# Sources are found by folder, one folder per layer (DESIGN.md): adding a file needs
# no edit here.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS src/sim/*.cpp)
file(GLOB ROS_SOURCES CONFIGURE_DEPENDS src/ros/*.cpp)
file(GLOB NODE_SOURCES CONFIGURE_DEPENDS src/nodes/*_node.cpp)
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
file(GLOB TOOL_SOURCES CONFIGURE_DEPENDS src/tools/*.cpp)

# Layer 1: trpo_core, Eigen only. Its include path deliberately holds no ROS folder,
# and check_core_includes fails the build if a core file includes anything else.
add_library(trpo_core ${CORE_SOURCES})
target_include_directories(trpo_core PUBLIC include)
target_link_libraries(trpo_core PUBLIC Eigen3::Eigen)
add_custom_target(check_core_includes ALL
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/cmake/check_core_includes.cmake
  COMMENT "Checking that trpo_core includes no ROS header")
add_dependencies(trpo_core check_core_includes)

# Layer 2: trpo_sim, MuJoCo, no ROS.
if(SIM_SOURCES)
  add_library(trpo_sim ${SIM_SOURCES})
  target_include_directories(trpo_sim PUBLIC include)
  target_link_libraries(trpo_sim PUBLIC trpo_core mujoco::mujoco)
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
  target_include_directories(bench_${name} PRIVATE ${catkin_INCLUDE_DIRS})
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
  target_link_libraries(${name} trpo_sim)
  target_compile_definitions(${name} PRIVATE TRPO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

install(DIRECTORY include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(DIRECTORY launch config urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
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
