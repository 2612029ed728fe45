// expert_driver_node: the scripted demonstrator (see rcbc/ros/expert_driver.h).
#include <ros/ros.h>

#include "rcbc/ros/expert_driver.h"
#include "rcbc/ros/master_watch.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "expert_driver");
  // Held outside the try: when the last NodeHandle goes, roscpp shuts down (and rosconsole
  // with it), so a constructor's error would never be printed.
  ros::NodeHandle nh, private_nh("~");
  // roscore gone: shut down, exit with MasterWatch::kExitCode (see MasterWatch).
  rcbc_ros::MasterWatch master_watch("expert_driver",
                                     "no more commands (the bridge's watchdog brakes the car); exiting");
  try {
    rcbc_ros::ExpertDriver driver(nh, private_nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("expert_driver: %s", e.what());
    return 1;
  }
  return master_watch.exitCode();
}
