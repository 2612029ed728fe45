// keyboard_teleop_node: drive TORCS from the terminal (see rcbc/ros/keyboard_teleop.h).
#include <ros/ros.h>

#include "rcbc/ros/keyboard_teleop.h"
#include "rcbc/ros/master_watch.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "keyboard_teleop");
  // Held outside the try: when the last NodeHandle goes, roscpp shuts down (and rosconsole
  // with it), so a constructor's error would never be printed.
  ros::NodeHandle nh, private_nh("~");
  // roscore gone: shut down, exit with MasterWatch::kExitCode (see MasterWatch).
  rcbc_ros::MasterWatch master_watch("keyboard_teleop",
                                     "no more commands (the bridge's watchdog brakes the car); exiting");
  try {
    rcbc_ros::KeyboardTeleop teleop(nh, private_nh);
    teleop.run();
  } catch (const std::exception& e) {
    ROS_FATAL("keyboard_teleop: %s", e.what());
    return 1;
  }
  return master_watch.exitCode();
}
