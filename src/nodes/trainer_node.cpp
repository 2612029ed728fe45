// trainer_node: trains RCBC or a baseline from demonstration bags (see rcbc/ros/trainer_node.h).
#include <ros/ros.h>

#include "rcbc/ros/master_watch.h"
#include "rcbc/ros/trainer_node.h"

int main(int argc, char** argv) {
  // Own SIGINT handling: Ctrl-C finishes the iteration and saves before exiting.
  ros::init(argc, argv, "trainer", ros::init_options::NoSigintHandler);
  rcbc_ros::TrainerNode::installSignalHandlers();
  // Held outside the try: when the last NodeHandle goes, roscpp shuts down (and rosconsole
  // with it), which would swallow the ROS_FATAL explaining why the node stopped.
  ros::NodeHandle nh, private_nh("~");
  // roscore gone: finish the iteration, save, exit 3 (not respawned: resume from the checkpoint).
  rcbc_ros::MasterWatch master_watch("trainer",
                                     "saving a checkpoint after the iteration in progress, then exiting (not "
                                     "respawned: resume from it with ~init_mode resume)");
  try {
    rcbc_ros::TrainerNode node(nh, private_nh);
    node.run();
  } catch (const std::exception& e) {
    ROS_FATAL("trainer: %s", e.what());
    return 1;
  }
  ros::shutdown();
  return master_watch.exitCode();
}
