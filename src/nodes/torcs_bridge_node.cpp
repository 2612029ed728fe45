// torcs_bridge_node: the link between ROS and TORCS (see rcbc/ros/torcs_bridge.h).
#include <csignal>

#include <ros/ros.h>

#include "rcbc/ros/torcs_bridge.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "torcs_bridge");
  // SIGTERM (roslaunch's second signal, `timeout`, `kill`) must also end the loop, so the
  // destructor stops the TORCS process this node started.
  std::signal(SIGTERM, [](int) { ros::requestShutdown(); });
  try {
    rcbc_ros::TorcsBridge bridge(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::AsyncSpinner spinner(2);  // commands and ~restart; this thread runs the SCR loop
    spinner.start();
    bridge.run();
  } catch (const std::exception& e) {
    ROS_FATAL("torcs_bridge: %s", e.what());
    return 1;
  }
  return 0;
}
