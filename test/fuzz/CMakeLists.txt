# The hardened builds (not catkin) of trpo_core, trpo_sim and the message conversions,
# under AddressSanitizer and UndefinedBehaviorSanitizer. Configured with clang-16 it
# builds one libFuzzer target per reader and message conversion (test/fuzz/*_fuzz.cpp);
# with g++ it builds the core and sim gtests. ./trpo test builds
# both (.ws/hardened, .ws/sanitize) and runs everything (scripts/hardened_tests.py);
# ./trpo fuzz runs the targets longer.
#   cmake -S test/fuzz -B .ws/hardened -DCMAKE_CXX_COMPILER=clang++-16 -DTRPO_DEVEL=.ws/devel
#   cmake -S test/fuzz -B .ws/sanitize -DCMAKE_CXX_COMPILER=g++ -DTRPO_DEVEL=.ws/devel
cmake_minimum_required(VERSION 3.10)
project(trpo_hardened CXX)
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(FUZZ ON)   # libFuzzer targets
else()
  set(FUZZ OFF)  # sanitized gtests
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(TRPO_DEVEL "" CACHE PATH "catkin devel space holding the generated trpo_ros message headers")
if(FUZZ AND NOT EXISTS ${TRPO_DEVEL}/include/trpo_ros/TrajectoryBatch.h)
  message(FATAL_ERROR "TRPO_DEVEL=${TRPO_DEVEL} has no generated messages: build the catkin workspace first")
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(urdfdom REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
find_library(ROSTIME rostime REQUIRED)
find_library(CPP_COMMON cpp_common REQUIRED)

# Sanitizers everywhere; with clang, -fsanitize=fuzzer-no-link gives the libraries the
# coverage instrumentation libFuzzer steers by. UBSan findings abort.
set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
if(FUZZ)
  set(DEBUG_INFO -g)  # line numbers in crash reports
else()
  set(DEBUG_INFO -g0)  # function names suffice; Eigen's debug info doubles g++'s build time
endif()
add_compile_options(-O1 ${DEBUG_INFO} ${SANITIZE} -Wall -Wno-unused-parameter)
add_link_options(${SANITIZE})
add_compile_definitions(TRPO_SOURCE_DIR="${ROOT}")
include_directories(${ROOT}/include ${TRPO_DEVEL}/include)

file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${ROOT}/src/core/*.cpp)
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS ${ROOT}/src/sim/*.cpp)
set(CONVERSION_SOURCES ${ROOT}/src/ros/batch_conversions.cpp ${ROOT}/src/ros/policy_conversions.cpp
    ${ROOT}/src/ros/sim_state_conversions.cpp ${ROOT}/src/ros/control_conversions.cpp)

add_library(core_hardened STATIC ${CORE_SOURCES})
target_link_libraries(core_hardened PUBLIC Eigen3::Eigen ZLIB::ZLIB)
add_library(sim_hardened STATIC ${SIM_SOURCES})
target_link_libraries(sim_hardened PUBLIC core_hardened mujoco::mujoco yaml-cpp)
# As in the catkin build: the built-in task files of this source tree.
target_compile_definitions(sim_hardened PRIVATE TRPO_TASK_DIRECTORY="${ROOT}/config/tasks"
                           TRPO_SHARE_FROM_BIN="../../share/trpo_ros")
if(FUZZ)
  add_library(conversions_hardened STATIC ${CONVERSION_SOURCES})
  target_link_libraries(conversions_hardened PUBLIC sim_hardened ${ROSTIME} ${CPP_COMMON})
  foreach(lib core_hardened sim_hardened conversions_hardened)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endif()

# The gtests of test/core and test/sim, as in the catkin build (g++ build).
if(NOT FUZZ)
file(GLOB CORE_TESTS CONFIGURE_DEPENDS ${ROOT}/test/core/*_test.cpp)
file(GLOB SIM_TESTS CONFIGURE_DEPENDS ${ROOT}/test/sim/*_test.cpp)
foreach(src ${CORE_TESTS} ${SIM_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${ROOT}/test/core)
  if(src IN_LIST SIM_TESTS)
    target_link_libraries(${name} sim_hardened urdfdom::urdfdom_model GTest::GTest Threads::Threads)
  else()
    target_link_libraries(${name} core_hardened GTest::GTest Threads::Threads)
  endif()
endforeach()
return()
endif()

# libFuzzer targets: test/fuzz/NAME_fuzz.cpp becomes NAME_fuzz.
file(GLOB FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} conversions_hardened)
endforeach()

# The binary seeds of the corpus (run by hand: write_seeds test/fuzz/corpus).
add_executable(write_seeds write_seeds.cpp)
target_link_libraries(write_seeds core_hardened)
