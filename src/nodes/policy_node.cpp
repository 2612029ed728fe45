// policy_node: turns vehicle/state into vehicle/command with a checkpoint (see rcbc/ros/policy_node.h).
#include <ros/ros.h>

#include "rcbc/ros/master_watch.h"
#include "rcbc/ros/policy_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "policy");
  // Held outside the try: when the last NodeHandle goes, roscpp shuts down (and rosconsole
  // with it), which would swallow the ROS_FATAL explaining why the node stopped.
  ros::NodeHandle nh, private_nh("~");
  // roscore gone: shut down, exit with MasterWatch::kExitCode (see MasterWatch).
  rcbc_ros::MasterWatch master_watch("policy",
                                     "no more commands (the bridge's watchdog brakes the car); exiting");
  try {
    rcbc_ros::PolicyNode node(nh, private_nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("policy: %s", e.what());
    return 1;
  }
  return master_watch.exitCode();
}
