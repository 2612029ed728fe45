// rostest: policy_node, driving with a checkpoint trained by behaviour cloning from
// bags/torcs_expert_demo.bag, completes a lap through the bridge without leaving the track.
// Judged on vehicle/state alone (last_lap_time, distance_raced, track_position, damage); the
// lap is awaited in simulated time (stamps), with a wall-time cap only against a hung run.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/PolicyStatus.h>
#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

namespace {

TEST(TorcsPolicyLap, CompletesALapOnTheTrack) {
  ros::NodeHandle nh;
  std::mutex m;
  std::uint64_t states = 0, off_track = 0, commands = 0;
  double max_abs_position = 0.0, lap_time = 0.0, lap_distance = 0.0, damage = 0.0, sim_time = 0.0;
  double speed_sum = 0.0;
  std::atomic<bool> lap_done{false};
  auto sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 100000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        if (lap_done) return;
        ++states;
        sim_time = s->header.stamp.toSec();
        speed_sum += s->speed_x;
        max_abs_position = std::max(max_abs_position, std::abs(s->track_position));
        if (std::abs(s->track_position) > 1.0) ++off_track;
        damage = s->damage;
        if (s->last_lap_time > 0) {
          lap_time = s->last_lap_time;
          lap_distance = s->distance_raced;
          lap_done = true;
        }
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  // The policy is the only publisher of vehicle/command.
  auto cmd_sub = nh.subscribe<rcbc::VehicleCommand>(
      "vehicle/command", 100000,
      [&](const rcbc::VehicleCommand::ConstPtr&) {
        std::lock_guard<std::mutex> lock(m);
        ++commands;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());

  // A lap of g-track-1 at the expert's pace takes ~125 s of simulated time; 300 s means lost.
  const double sim_limit = 300.0;
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(50.0);
  auto waiting = [&] {
    std::lock_guard<std::mutex> lock(m);
    return !lap_done && sim_time < sim_limit;
  };
  while (waiting() && ros::ok() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  std::lock_guard<std::mutex> lock(m);
  ASSERT_TRUE(lap_done) << "no lap within " << sim_time << " s of simulated time (" << states << " states, "
                        << commands << " policy commands, max |track_position| " << max_abs_position << ")";
  const double mean_speed = speed_sum / static_cast<double>(states);
  std::printf(
      "policy lap %.2f s, %.0f m raced, mean speed %.1f m/s, max |track_position| %.3f, damage %.0f, "
      "%llu states, %llu policy commands\n",
      lap_time, lap_distance, mean_speed, max_abs_position, damage, static_cast<unsigned long long>(states),
      static_cast<unsigned long long>(commands));
  RecordProperty("lap_time_s", std::to_string(lap_time));
  EXPECT_EQ(off_track, 0u) << "the policy left the track (max |track_position| " << max_abs_position << ")";
  EXPECT_EQ(damage, 0.0) << "the policy hit something";
  EXPECT_GT(lap_distance, 2000.0) << "g-track-1 is 2057 m long";
  EXPECT_LT(lap_time, 200.0);
  // The policy drove: (nearly) every state was answered by it.
  EXPECT_GE(commands, states * 9 / 10);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "torcs_policy_lap_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
