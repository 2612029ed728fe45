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

#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

namespace {

TEST(TorcsPolicyLap, CompletesALapOnTheTrack) {
  ros::NodeHandle nh;
  std::mutex m;
  std::uint64_t states = 0, off_track = 0, first_tick = 0, last_tick = 0;
  double max_abs_position = 0.0, lap_time = 0.0, lap_distance = 0.0, damage = 0.0, sim_time = 0.0;
  double speed_sum = 0.0;
  std::atomic<bool> lap_done{false};
  double lap_end = 1e9;  // stamp at which the lap was seen complete
  // What the car got each tick: the policy's command, or the watchdog's safe action (brake 1,
  // throttle 0, wheel centred) before the bridge is connected to the policy (the race starts
  // once the states have their subscribers) or when an answer came too late.
  double drive_start = -1.0;  // stamp of the first policy action applied
  std::uint64_t policy_ticks = 0, held_ticks = 0;
  auto applied_sub = nh.subscribe<rcbc::VehicleCommand>(
      "vehicle/applied_command", 100000,
      [&](const rcbc::VehicleCommand::ConstPtr& c) {
        std::lock_guard<std::mutex> lock(m);
        const double t = c->header.stamp.toSec();
        if (t > lap_end) return;
        const bool safe = c->throttle == 0.0 && c->brake == 1.0 && c->steering == 0.0;
        if (!safe && drive_start < 0) drive_start = t;
        if (drive_start >= 0) ++(safe ? held_ticks : policy_ticks);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());

  // Connected to the bridge before the states are subscribed: the race starts only then
  // (wait_for_subscribers 2: policy_node and this test), so no applied action is missed.
  const ros::WallTime connect_by = ros::WallTime::now() + ros::WallDuration(30.0);
  while (applied_sub.getNumPublishers() == 0 && ros::ok() && ros::WallTime::now() < connect_by)
    ros::WallDuration(0.01).sleep();
  ASSERT_GT(applied_sub.getNumPublishers(), 0u) << "the bridge does not publish vehicle/applied_command";
  auto sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 100000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        if (lap_done) return;
        if (states == 0) first_tick = s->tick;
        last_tick = s->tick;
        ++states;
        sim_time = s->header.stamp.toSec();
        speed_sum += s->speed_x;
        max_abs_position = std::max(max_abs_position, std::abs(s->track_position));
        if (std::abs(s->track_position) > 1.0) ++off_track;
        damage = s->damage;
        if (s->last_lap_time > 0) {
          lap_time = s->last_lap_time;
          lap_distance = s->distance_raced;
          lap_end = s->header.stamp.toSec();
          lap_done = true;
        }
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  // A lap of g-track-1 at the expert's pace takes ~125 s of simulated time; 300 s means lost.
  const double sim_limit = 300.0;
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(45.0);
  auto waiting = [&] {
    std::lock_guard<std::mutex> lock(m);
    return !lap_done && sim_time < sim_limit;
  };
  while (waiting() && ros::ok() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  std::lock_guard<std::mutex> lock(m);
  ASSERT_TRUE(lap_done) << "no lap within " << sim_time << " s of simulated time (" << states
                        << " states, policy driving from " << drive_start << " s, max |track_position| "
                        << max_abs_position << ")";
  ASSERT_GE(drive_start, 0.0) << "no policy action reached the car";
  const double mean_speed = speed_sum / static_cast<double>(states);
  // TORCS times the lap from the race start; the car may have been held at the grid until
  // the bridge connected to policy_node.
  const double driven = lap_time - drive_start;
  std::printf(
      "policy lap %.2f s (policy driving from %.2f s: %.2f s), %.0f m raced, mean speed %.1f m/s, max "
      "|track_position| %.3f, damage %.0f; %llu ticks of policy actions, %llu held by the watchdog\n",
      lap_time, drive_start, driven, lap_distance, mean_speed, max_abs_position, damage,
      static_cast<unsigned long long>(policy_ticks), static_cast<unsigned long long>(held_ticks));
  RecordProperty("lap_time_s", std::to_string(lap_time));
  EXPECT_EQ(off_track, 0u) << "the policy left the track (max |track_position| " << max_abs_position << ")";
  EXPECT_EQ(damage, 0.0) << "the policy hit something";
  EXPECT_GT(lap_distance, 2000.0) << "g-track-1 is 2057 m long";
  EXPECT_LT(driven, 200.0) << "the expert it imitates laps in ~126 s";
  // Every tick seen (or nearly: what the judgement rests on).
  const std::uint64_t ticks = last_tick - first_tick + 1;
  std::printf("%llu of %llu states received\n", static_cast<unsigned long long>(states),
              static_cast<unsigned long long>(ticks));
  EXPECT_GE(states, ticks * 99 / 100) << "states were lost";
  // (TORCS's lap timer also counts the seconds before the first tick; the ticks are stamped.)
  EXPECT_GE(static_cast<double>(policy_ticks + held_ticks), 0.99 * (lap_end - drive_start) / 0.02)
      << "applied actions were lost";
  // The policy drove the lap: once it took over, (nearly) every applied action was its own.
  EXPECT_LE(held_ticks, (policy_ticks + held_ticks) / 20)
      << "the watchdog held the car for " << held_ticks << " ticks";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "torcs_policy_lap_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
