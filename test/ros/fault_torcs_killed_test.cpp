// kill -9 of the bridge's torcs-bin while the car drives: ERROR on /diagnostics naming the
// death, commands sent meanwhile are dropped, TORCS is relaunched, the new race is held
// braked until a fresh command, vehicle/state resumes and the loss is counted.
#include <signal.h>

#include <atomic>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

#include "diagnostic_status_subscription.h"
#include "rcbc/ros/expert_driver.h"
#include "wait_until.h"

namespace {

TEST(FaultTorcsKilled, BridgeReportsRelaunchesAndResumesSafely) {
  ros::NodeHandle nh;
  rcbc_ros::ExpertControlLaw law{rcbc_ros::ExpertDriverParameters{}};
  constexpr int kSilentStates = 20;  // states of the new race the test leaves unanswered
  std::mutex m;
  bool killed = false;
  double max_speed = 0.0;
  std::uint64_t last_tick = 0;
  double new_race_first_stamp = -1.0;  // stamp of the relaunched race's first state
  int new_race_states = 0;
  double new_race_max_speed = 0.0;
  std::map<double, rcbc::VehicleCommand> applied;  // by stamp, from the new race on
  std::map<std::string, std::string> link;         // SCR link values, latest
  int link_level = -1;
  std::string link_message, error_message;
  auto pub = nh.advertise<rcbc::VehicleCommand>("vehicle/command", 100);
  auto state_sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 100000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        if (killed && new_race_first_stamp < 0 && s->tick < last_tick)
          new_race_first_stamp = s->header.stamp.toSec();
        last_tick = s->tick;
        if (new_race_first_stamp >= 0) {
          ++new_race_states;
          new_race_max_speed = std::max(new_race_max_speed, s->speed_x);
          if (new_race_states <= kSilentStates) return;  // the bridge must hold the car itself
        } else {
          max_speed = std::max(max_speed, s->speed_x);
        }
        pub.publish(law.compute(*s));
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto applied_sub = nh.subscribe<rcbc::VehicleCommand>(
      "vehicle/applied_command", 100000,
      [&](const rcbc::VehicleCommand::ConstPtr& c) {
        std::lock_guard<std::mutex> lock(m);
        if (new_race_first_stamp >= 0 && c->header.stamp.toSec() >= new_race_first_stamp)
          applied[c->header.stamp.toSec()] = *c;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto diag_sub = subscribeDiagnosticStatus(nh, "SCR link", [&](const diagnostic_msgs::DiagnosticStatus& st) {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& kv : st.values) link[kv.key] = kv.value;
    link_level = st.level;
    link_message = st.message;
    if (killed && st.level == diagnostic_msgs::DiagnosticStatus::ERROR && error_message.empty())
      error_message = st.message;
  });
  auto wait = [&](double seconds, auto&& pred) { return waitLocked(m, seconds, pred); };

  ASSERT_TRUE(wait(45.0, [&] { return max_speed > 10.0 && !link["TORCS pid"].empty(); }))
      << "never reached 10 m/s with a TORCS pid on /diagnostics (max " << max_speed << ")";
  int old_pid = 0;
  {
    std::lock_guard<std::mutex> lock(m);
    old_pid = std::atoi(link["TORCS pid"].c_str());
    killed = true;
  }
  ASSERT_GT(old_pid, 0);
  const ros::WallTime kill_time = ros::WallTime::now();
  ASSERT_EQ(::kill(old_pid, SIGKILL), 0);

  // While TORCS is gone, a driver keeps commanding full throttle: none of it may carry over.
  rcbc::VehicleCommand floor_it;
  floor_it.throttle = 1.0;
  floor_it.steering = 0.3;
  const ros::WallTime error_by = ros::WallTime::now() + ros::WallDuration(10.0);
  while (ros::WallTime::now() < error_by) {
    {
      std::lock_guard<std::mutex> lock(m);
      if (!error_message.empty() || new_race_first_stamp >= 0) break;
    }
    floor_it.header.stamp = ros::Time::now();
    pub.publish(floor_it);
    ros::WallDuration(0.005).sleep();
  }
  const double noticed_s = (ros::WallTime::now() - kill_time).toSec();
  ASSERT_TRUE(wait(30.0, [&] { return new_race_states > kSilentStates + 250 && new_race_max_speed > 5.0; }))
      << "vehicle/state did not resume with the car driving (states in the new race " << new_race_states
      << ", max speed " << new_race_max_speed << ")";
  const double resumed_s = (ros::WallTime::now() - kill_time).toSec();
  // The next report carries the counters of the recovery.
  ASSERT_TRUE(wait(
      5.0,
      [&] { return link_level == diagnostic_msgs::DiagnosticStatus::OK && link["TORCS deaths"] == "1"; }))
      << "SCR link: level " << link_level << " '" << link_message << "'";

  std::lock_guard<std::mutex> lock(m);
  std::printf(
      "TORCS pid %d killed; /diagnostics ERROR after %.2f s: '%s'; states again and driving after %.2f s; "
      "%s ticks lost, %s s (wall) without states\n",
      old_pid, noticed_s, error_message.c_str(), resumed_s, link["ticks lost (last TORCS death)"].c_str(),
      link["wall time without states (s, last TORCS death)"].c_str());
  EXPECT_NE(error_message.find("TORCS died"), std::string::npos) << error_message;
  EXPECT_NE(error_message.find("signal 9"), std::string::npos) << error_message;
  EXPECT_NE(error_message.find(std::to_string(old_pid)), std::string::npos) << error_message;
  EXPECT_NE(std::atoi(link["TORCS pid"].c_str()), old_pid);
  EXPECT_NE(::kill(old_pid, 0), 0) << "the killed torcs-bin was not reaped";
  EXPECT_GT(std::atol(link["ticks lost (last TORCS death)"].c_str()), 100);
  EXPECT_GT(std::atof(link["wall time without states (s, last TORCS death)"].c_str()), 0.0);
  EXPECT_EQ(link["relaunches"], "1");

  // The new race: the unanswered first states got the safe action (nothing from before the
  // death, nor the full-throttle commands sent meanwhile, reached the car); then the test's
  // answers drove it.
  ASSERT_GE(applied.size(), static_cast<std::size_t>(kSilentStates + 50));
  int i = 0, driven = 0;
  for (const auto& [stamp, c] : applied) {
    EXPECT_FALSE(c.throttle == 1.0 && c.steering == 0.3)
        << "a full-throttle command sent while TORCS was gone reached the car at " << stamp;
    if (i++ < kSilentStates) {
      EXPECT_EQ(c.brake, 1.0) << "state " << i << " of the new race";
      EXPECT_EQ(c.throttle, 0.0) << "state " << i << " of the new race";
      EXPECT_EQ(c.steering, 0.0) << "state " << i << " of the new race";
    } else if (c.throttle > 0.0) {
      ++driven;
    }
  }
  EXPECT_GT(driven, 50) << "the fresh commands did not drive the relaunched car";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fault_torcs_killed_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
