// expert_driver_node: the scripted demonstrator (see rcbc/ros/expert_driver.h).
#include <ros/ros.h>

#include "rcbc/ros/expert_driver.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "expert_driver");
  // Held outside the try: when the last NodeHandle goes, roscpp shuts down (and rosconsole
  // with it), so a constructor's error would never be printed.
  ros::NodeHandle nh, private_nh("~");
  try {
    rcbc_ros::ExpertDriver driver(nh, private_nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("expert_driver: %s", e.what());
    return 1;
  }
  return 0;
}
