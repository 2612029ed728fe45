cmake_minimum_required(VERSION 3.16)
project(rcbc C CXX)

# RCBC_CORE_ONLY builds the ROS-free core and its unit tests with plain CMake (no catkin,
# no roscore): fast iteration, sanitizer builds, and proof that the core needs no ROS.
option(RCBC_CORE_ONLY "Build only the ROS-free core library and its unit tests" OFF)
option(RCBC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(RCBC_TORCS_HEADERS "" CACHE PATH
    "TORCS 1.3.7 source tree holding the headers (scripts/fetch_torcs_headers); empty: skip the TORCS driver module")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  # Learning tests and benchmarks are only meaningful optimised.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
if(RCBC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings for our own targets only (not for generated message code or third-party headers).
function(rcbc_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
endfunction()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)    # number formatting (rcbc/common/number_format.h)
find_package(ZLIB REQUIRED)   # CRC-32 of checkpoints

set(RCBC_ROS_COMPONENTS roscpp rosbag std_msgs geometry_msgs nav_msgs diagnostic_msgs
    diagnostic_updater tf2 tf2_ros rosgraph_msgs std_srvs nodelet pluginlib)

if(NOT RCBC_CORE_ONLY)
  find_package(catkin REQUIRED COMPONENTS ${RCBC_ROS_COMPONENTS} message_generation)
  add_message_files(FILES VehicleState.msg VehicleCommand.msg Transition.msg TrainingStatus.msg PolicyStatus.msg
    PolicyBroadcast.msg RolloutBatch.msg FinishedEpisode.msg)
  add_service_files(FILES SetAlpha.srv JoinRollout.srv)
  generate_messages(DEPENDENCIES std_msgs)
  catkin_package(
    INCLUDE_DIRS include
    LIBRARIES rcbc_core rcbc_ros
    CATKIN_DEPENDS ${RCBC_ROS_COMPONENTS} message_runtime
    DEPENDS EIGEN3)
  set(RCBC_LIB_DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
  set(RCBC_BIN_DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
else()
  enable_testing()
  set(RCBC_LIB_DESTINATION lib)
  set(RCBC_BIN_DESTINATION bin)
endif()

# ---------------------------------------------------------------------------------------
# Core: Eigen, MuJoCo and the standard library only. Never includes a ROS header.
file(GLOB RCBC_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/core/*/*.cpp)
add_library(rcbc_core ${RCBC_CORE_SOURCES})
target_include_directories(rcbc_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(rcbc_core PUBLIC Eigen3::Eigen mujoco::mujoco Threads::Threads fmt::fmt PRIVATE ZLIB::ZLIB)
target_compile_definitions(rcbc_core PUBLIC EIGEN_MPL2_ONLY)
rcbc_warnings(rcbc_core)

# ---------------------------------------------------------------------------------------
# ROS layer: message conversion, bag I/O, one class per node; nodes; tools.
if(NOT RCBC_CORE_ONLY)
  file(GLOB RCBC_ROS_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/ros/*.cpp)
  if(RCBC_ROS_SOURCES)
    add_library(rcbc_ros ${RCBC_ROS_SOURCES})
  else()
    add_library(rcbc_ros INTERFACE)
  endif()
  get_target_property(_rcbc_ros_type rcbc_ros TYPE)
  if(_rcbc_ros_type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(rcbc_ros INTERFACE include ${catkin_INCLUDE_DIRS})
    target_link_libraries(rcbc_ros INTERFACE rcbc_core ${catkin_LIBRARIES})
  else()
    target_include_directories(rcbc_ros PUBLIC include ${catkin_INCLUDE_DIRS})
    target_link_libraries(rcbc_ros PUBLIC rcbc_core ${catkin_LIBRARIES})
    add_dependencies(rcbc_ros ${PROJECT_NAME}_generate_messages_cpp)
    rcbc_warnings(rcbc_ros)
  endif()

  find_package(yaml-cpp REQUIRED)  # tools and nodes read YAML; the core never does
  find_package(CLI11 REQUIRED)     # the tools' command lines
  # Every src/nodes/<name>.cpp and src/tools/<name>.cpp is one program of that name.
  file(GLOB RCBC_PROGRAMS CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/src/nodes/*.cpp ${PROJECT_SOURCE_DIR}/src/tools/*.cpp)
  foreach(src ${RCBC_PROGRAMS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} rcbc_ros yaml-cpp CLI11::CLI11)
    add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
    rcbc_warnings(${name})
    install(TARGETS ${name} RUNTIME DESTINATION ${RCBC_BIN_DESTINATION})
  endforeach()

  # The driving nodes as nodelets (nodelet_plugins.xml): one library for the manager to load.
  add_library(rcbc_nodelets ${PROJECT_SOURCE_DIR}/src/nodelets/driving_nodelets.cpp)
  target_link_libraries(rcbc_nodelets rcbc_ros yaml-cpp)
  add_dependencies(rcbc_nodelets ${PROJECT_NAME}_generate_messages_cpp)
  rcbc_warnings(rcbc_nodelets)
  # class_loader's headers (PLUGINLIB_EXPORT_CLASS) trip -Wnon-virtual-dtor; not our code.
  target_compile_options(rcbc_nodelets PRIVATE -Wno-non-virtual-dtor)

  install(TARGETS rcbc_core rcbc_ros rcbc_nodelets
    ARCHIVE DESTINATION ${RCBC_LIB_DESTINATION} LIBRARY DESTINATION ${RCBC_LIB_DESTINATION})
  install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
  install(DIRECTORY include/rcbc/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
  install(DIRECTORY launch config bags DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
endif()

# ---------------------------------------------------------------------------------------
# TORCS robot module (GPL-2.0-or-later, see src/torcs_driver/LICENSE): needs the headers.
if(RCBC_TORCS_HEADERS AND EXISTS "${RCBC_TORCS_HEADERS}" AND EXISTS "${PROJECT_SOURCE_DIR}/src/torcs_driver/CMakeLists.txt")
  add_subdirectory(src/torcs_driver)
elseif(NOT RCBC_CORE_ONLY)
  message(STATUS "rcbc: RCBC_TORCS_HEADERS not set, the TORCS driver module is not built")
endif()

# ---------------------------------------------------------------------------------------
# Tests: test/unit/<name>_test.cpp is one gtest binary each (core only, no roscore);
# test/ros/<name>.test with test/ros/<name>_test.cpp is one rostest each.
# Benchmarks (test/bench/*.cpp) are built, never run as tests.
if(RCBC_CORE_ONLY OR CATKIN_ENABLE_TESTING)
  if(RCBC_CORE_ONLY)
    find_package(GTest REQUIRED)
  endif()
  function(rcbc_add_unit_test src)
    get_filename_component(name ${src} NAME_WE)
    if(RCBC_CORE_ONLY)
      add_executable(rcbc_${name} ${src})
      target_link_libraries(rcbc_${name} GTest::gtest_main)
      add_test(NAME rcbc_${name} COMMAND rcbc_${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    else()
      catkin_add_gtest(rcbc_${name} ${src} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      target_link_libraries(rcbc_${name} gtest_main)
    endif()
    target_link_libraries(rcbc_${name} rcbc_core)
    target_compile_definitions(rcbc_${name} PRIVATE RCBC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    rcbc_warnings(rcbc_${name})
  endfunction()
  file(GLOB RCBC_UNIT_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/unit/*_test.cpp)
  foreach(src ${RCBC_UNIT_TESTS})
    rcbc_add_unit_test(${src})
  endforeach()

  file(GLOB RCBC_BENCHES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/bench/*.cpp)
  if(RCBC_CORE_ONLY)
    # test/bench/ros_*.cpp (and policy_latency.cpp, remote_collection.cpp) talk to a
    # roscore: catkin builds only.
    list(FILTER RCBC_BENCHES EXCLUDE REGEX "/(ros_[^/]*|policy_latency|remote_collection)\\.cpp$")
  endif()
  foreach(src ${RCBC_BENCHES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} rcbc_core)
    if(NOT RCBC_CORE_ONLY)
      target_link_libraries(${name} rcbc_ros)
      add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
    endif()
    target_compile_definitions(${name} PRIVATE RCBC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    rcbc_warnings(${name})
  endforeach()

  if(NOT RCBC_CORE_ONLY)
    # test/ros_unit/<name>_test.cpp: gtests of the ROS layer that need no roscore (bags, conversions).
    file(GLOB RCBC_ROS_UNIT_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/ros_unit/*_test.cpp)
    foreach(src ${RCBC_ROS_UNIT_TESTS})
      get_filename_component(name ${src} NAME_WE)
      catkin_add_gtest(rcbc_${name} ${src} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      target_link_libraries(rcbc_${name} rcbc_ros gtest_main)
      add_dependencies(rcbc_${name} ${PROJECT_NAME}_generate_messages_cpp)
      target_compile_definitions(rcbc_${name} PRIVATE RCBC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
      rcbc_warnings(rcbc_${name})
    endforeach()

    find_package(rostest REQUIRED)
    file(GLOB RCBC_ROSTESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/ros/*.test)
    foreach(launch ${RCBC_ROSTESTS})
      get_filename_component(name ${launch} NAME_WE)
      set(src ${PROJECT_SOURCE_DIR}/test/ros/${name}_test.cpp)
      if(EXISTS ${src})
        add_rostest_gtest(rcbc_${name}_rostest ${launch} ${src})
        target_link_libraries(rcbc_${name}_rostest rcbc_ros ${GTEST_LIBRARIES})
        add_dependencies(rcbc_${name}_rostest ${PROJECT_NAME}_generate_messages_cpp)
        target_compile_definitions(rcbc_${name}_rostest PRIVATE RCBC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
        rcbc_warnings(rcbc_${name}_rostest)
      else()
        add_rostest(${launch})
      endif()
    endforeach()
  endif()

  if(EXISTS ${PROJECT_SOURCE_DIR}/test/fuzz/CMakeLists.txt)
    add_subdirectory(test/fuzz)
  endif()

  if(NOT RCBC_CORE_ONLY)
    # test/scripts/<name>_test.py: Python unittests of the scripts in scripts/, each writing its own
    # JUnit result (--xunit) for catkin_test_results.
    file(GLOB RCBC_SCRIPT_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/scripts/*_test.py)
    foreach(src ${RCBC_SCRIPT_TESTS})
      get_filename_component(name ${src} NAME_WE)
      catkin_run_tests_target("scripts" ${name} "scripts-${name}.xml"
        COMMAND "/usr/bin/python3 ${src} --xunit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scripts-${name}.xml"
        WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    endforeach()
  endif()
endif()
