// Control steps per second through the ROS bridge: this node answers every vehicle/state
// with one vehicle/command (stamp copied, so the bridge's synchronous mode applies it at the
// same tick) and counts the states it gets, in wall time and in simulated ticks.
//
//   roslaunch rcbc torcs.launch port:=0 laps:=20 wait_for_subscribers:=1 &
//   rosrun rcbc ros_bridge_steps [seconds=10]
//
// Prints states/s (wall), the real-time factor and how many ticks were skipped (a tick that
// the bridge published without this node's answer shows up as a gap in VehicleState::tick).
#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>
#include <ros/ros.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  ros::init(argc, argv, "ros_bridge_steps", ros::init_options::AnonymousName);
  const double seconds = argc > 1 ? std::stod(argv[1]) : 10.0;
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<rcbc::VehicleCommand>("vehicle/command", 10);
  using Clock = std::chrono::steady_clock;
  Clock::time_point first;
  long long states = 0, first_tick = -1, last_tick = -1, gaps = 0;
  rcbc::VehicleCommand cmd;
  ros::Subscriber sub =
      nh.subscribe<rcbc::VehicleState>("vehicle/state", 100, [&](const rcbc::VehicleState::ConstPtr& s) {
        if (states == 0) {
          first = Clock::now();
          first_tick = static_cast<long long>(s->tick);
        } else if (static_cast<long long>(s->tick) != last_tick + 1) {
          ++gaps;
        }
        last_tick = static_cast<long long>(s->tick);
        ++states;
        // A plain keep-in-lane law: the cost of the driver is not what is measured.
        cmd.header.stamp = s->header.stamp;
        cmd.steering = std::max(-1.0, std::min(1.0, 2.0 * s->angle - 0.5 * s->track_position));
        cmd.throttle = s->speed_x < 15.0 ? 0.4 : 0.0;
        cmd.brake = 0.0;
        cmd.gear = 0;
        pub.publish(cmd);
      });
  std::printf("waiting for vehicle/state (start the bridge: roslaunch rcbc torcs.launch)...\n");
  while (ros::ok()) {
    ros::spinOnce();
    if (states > 0 && std::chrono::duration<double>(Clock::now() - first).count() >= seconds) break;
    if (states == 0) ros::WallDuration(0.001).sleep();
  }
  if (states < 2) {
    std::fprintf(stderr, "ros_bridge_steps: no states received\n");
    return 1;
  }
  const double wall = std::chrono::duration<double>(Clock::now() - first).count();
  const double sim = 0.02 * static_cast<double>(last_tick - first_tick);
  std::printf(
      "through the ROS bridge: %lld states in %.2f s wall = %.0f control steps/s, %.0fx real time; "
      "%lld tick gaps\n",
      states, wall, states / wall, sim / wall, gaps);
  return 0;
}
