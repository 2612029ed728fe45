#pragma once
// The main() of a rostest gtest: gtest's and roscpp's set-up, a spinner for the test's
// subscriptions and service calls, then every test.
#include <gtest/gtest.h>
#include <ros/ros.h>

inline int runRostests(int argc, char** argv, const char* node_name, int spinner_threads = 1) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, node_name);
  ros::NodeHandle nh;  // held while the tests run: roscpp shuts down with the last handle
  ros::AsyncSpinner spinner(spinner_threads);
  spinner.start();
  return RUN_ALL_TESTS();
}
