// When commands stop, the bridge brakes within ~command_timeout of simulated time.
#include <atomic>
#include <mutex>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

#include "rcbc/ros/expert_driver.h"

namespace {

TEST(CommandTimeout, BridgeBrakesWhenCommandsStop) {
  ros::NodeHandle nh;
  double timeout = 0.0;
  ASSERT_TRUE(nh.getParam("torcs_bridge/command_timeout", timeout));
  rcbc_ros::ExpertControlLaw law{rcbc_ros::ExpertDriverParameters{}};
  std::mutex m;
  std::atomic<bool> driving{true};
  double stop_stamp = -1.0, stop_speed = 0.0;
  std::vector<std::pair<double, double>> speeds;  // (stamp, speed_x) after the stop
  std::vector<rcbc::VehicleCommand> applied;      // after the stop
  auto pub = nh.advertise<rcbc::VehicleCommand>("vehicle/command", 10);
  auto state_sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 100000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        if (driving) {
          pub.publish(law.compute(*s));
          if (s->speed_x > 15.0) {  // up to speed: this is the last command
            stop_stamp = s->header.stamp.toSec();
            stop_speed = s->speed_x;
            driving = false;
          }
        } else {
          speeds.emplace_back(s->header.stamp.toSec(), s->speed_x);
        }
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto applied_sub = nh.subscribe<rcbc::VehicleCommand>(
      "vehicle/applied_command", 100000,
      [&](const rcbc::VehicleCommand::ConstPtr& c) {
        std::lock_guard<std::mutex> lock(m);
        if (stop_stamp >= 0 && c->header.stamp.toSec() > stop_stamp) applied.push_back(*c);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());

  // Drive until 15 m/s, then watch 2 s of simulated time.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(45.0);
  auto watched = [&] {
    std::lock_guard<std::mutex> lock(m);
    return !speeds.empty() && speeds.back().first - stop_stamp >= 2.0 && !applied.empty() &&
           applied.back().header.stamp.toSec() - stop_stamp >= 2.0;
  };
  while (!watched() && ros::ok() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  std::lock_guard<std::mutex> lock(m);
  ASSERT_GE(stop_stamp, 0.0) << "never reached 15 m/s";
  ASSERT_FALSE(applied.empty());
  ASSERT_FALSE(speeds.empty());

  // The last command holds until it is older than the timeout, then the watchdog brakes.
  double first_hold = -1.0;
  for (const auto& c : applied) {
    const double age = c.header.stamp.toSec() - stop_stamp;
    const bool safe = c.throttle == 0.0 && c.brake == 1.0 && c.steering == 0.0;
    if (safe && first_hold < 0) first_hold = age;
    if (!safe) {
      EXPECT_LE(age, timeout + 1e-6) << "the stale command was still applied at age " << age;
    }
  }
  std::printf("commands stopped at %.2f s (%.1f m/s); watchdog braked %.3f s later (timeout %.3f s)\n",
              stop_stamp, stop_speed, first_hold, timeout);
  ASSERT_GE(first_hold, 0.0) << "the watchdog never braked";
  EXPECT_GT(first_hold, timeout - 1e-6) << "braked before the timeout";
  EXPECT_LE(first_hold, timeout + 0.02 + 1e-6) << "braked later than one tick after the timeout";
  // And it stays braked: every later applied action is the safe one.
  for (const auto& c : applied) {
    if (c.header.stamp.toSec() - stop_stamp <= timeout + 0.02 + 1e-6) continue;
    EXPECT_EQ(c.brake, 1.0);
    EXPECT_EQ(c.throttle, 0.0);
    EXPECT_EQ(c.steering, 0.0);
  }
  // The car slows down: 2 s of full braking takes far more than 5 m/s off 15 m/s.
  EXPECT_LT(speeds.back().second, stop_speed - 5.0);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "command_timeout_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
