// The expert completes a lap through the bridge without leaving the track.
#include <atomic>
#include <cmath>
#include <mutex>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/VehicleState.h>

namespace {

TEST(ExpertLap, CompletesALapOnTheTrack) {
  ros::NodeHandle nh;
  std::mutex m;
  std::uint64_t states = 0, off_track = 0;
  double max_abs_position = 0.0, lap_time = 0.0, lap_distance = 0.0, damage = 0.0, max_speed = 0.0;
  std::atomic<bool> lap_done{false};
  auto sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 100000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        if (lap_done) return;
        ++states;
        max_abs_position = std::max(max_abs_position, std::abs(s->track_position));
        if (std::abs(s->track_position) > 1.0) ++off_track;
        max_speed = std::max(max_speed, s->speed_x);
        damage = s->damage;
        if (s->last_lap_time > 0) {
          lap_time = s->last_lap_time;
          lap_distance = s->distance_raced;
          lap_done = true;
        }
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(50.0);
  while (!lap_done && ros::ok() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  std::lock_guard<std::mutex> lock(m);
  ASSERT_TRUE(lap_done) << "no lap completed within 50 s of wall time; " << states << " states seen";
  RecordProperty("lap_time_s", std::to_string(lap_time));
  std::printf("lap %.2f s, %.0f m raced, max |track_position| %.3f, max speed %.1f m/s, %llu states\n",
              lap_time, lap_distance, max_abs_position, max_speed, static_cast<unsigned long long>(states));
  EXPECT_EQ(off_track, 0u) << "the expert left the track (max |track_position| " << max_abs_position << ")";
  EXPECT_LT(max_abs_position, 0.9);
  EXPECT_EQ(damage, 0.0) << "the expert hit something";
  EXPECT_GT(lap_distance, 2000.0) << "g-track-1 is 2057 m long";
  // Moderate, not optimal: 70 km/h cruise, never much faster.
  EXPECT_LT(max_speed, 22.0);
  EXPECT_GT(lap_time, 90.0);
  EXPECT_LT(lap_time, 200.0);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "expert_lap_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
