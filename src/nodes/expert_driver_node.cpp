// expert_driver_node: the scripted demonstrator (see rcbc/ros/expert_driver.h).
#include <ros/ros.h>

#include "rcbc/ros/expert_driver.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "expert_driver");
  try {
    rcbc_ros::ExpertDriver driver(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("expert_driver: %s", e.what());
    return 1;
  }
  return 0;
}
