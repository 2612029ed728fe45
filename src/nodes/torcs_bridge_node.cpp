// torcs_bridge_node: the link between ROS and TORCS (see rcbc/ros/torcs_bridge.h).
#include <csignal>

#include <ros/ros.h>

#include "rcbc/ros/master_watch.h"
#include "rcbc/ros/torcs_bridge.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "torcs_bridge");
  // SIGTERM (roslaunch's second signal, `timeout`, `kill`) must also end the loop, so the
  // destructor stops the TORCS process this node started.
  std::signal(SIGTERM, [](int) { ros::requestShutdown(); });
  // Held outside the try: when the last NodeHandle goes, roscpp shuts down (and rosconsole
  // with it), so a constructor's error would never be printed.
  ros::NodeHandle nh, private_nh("~");
  try {
    rcbc_ros::TorcsBridge bridge(nh, private_nh);
    ros::AsyncSpinner spinner(2);  // commands and ~restart; this thread runs the SCR loop
    spinner.start();
    bridge.run();
    // roscore gone: the bridge braked the car; exit with MasterWatch's status.
    if (bridge.masterLost()) return rcbc_ros::MasterWatch::kExitCode;
  } catch (const std::exception& e) {
    ROS_FATAL("torcs_bridge: %s", e.what());
    return 1;
  }
  return 0;
}
