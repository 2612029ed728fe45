// rollout_worker_node: collects trainer_node's rollouts on its own env (see rcbc/ros/rollout_worker_node.h).
#include <ros/ros.h>

#include "rcbc/ros/master_watch.h"
#include "rcbc/ros/rollout_worker_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "rollout_worker");
  // Held outside the try: when the last NodeHandle goes, roscpp shuts down (and rosconsole
  // with it), which would swallow the ROS_FATAL explaining why the node stopped.
  ros::NodeHandle nh, private_nh("~");
  rcbc_ros::MasterWatch master_watch("rollout_worker", "exiting (the trainer collects this worker's slices)");
  try {
    rcbc_ros::RolloutWorkerNode node(nh, private_nh);
    node.run();
  } catch (const std::exception& e) {
    ROS_FATAL("rollout_worker: %s", e.what());
    return 1;
  }
  return master_watch.exitCode();
}
