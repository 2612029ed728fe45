// keyboard_teleop_node: drive TORCS from the terminal (see rcbc/ros/keyboard_teleop.h).
#include <ros/ros.h>

#include "rcbc/ros/keyboard_teleop.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "keyboard_teleop");
  try {
    rcbc_ros::KeyboardTeleop teleop(ros::NodeHandle(), ros::NodeHandle("~"));
    teleop.run();
  } catch (const std::exception& e) {
    ROS_FATAL("keyboard_teleop: %s", e.what());
    return 1;
  }
  return 0;
}
