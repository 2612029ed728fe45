// rostest: policy_node is killed (SIGKILL) while it drives; the bridge brakes within
// ~command_timeout of simulated time after the last command it sent, keeps the safe action
// (brake 1, throttle 0, wheel centred) and the car comes to a stand. All times are simulated
// (message stamps); wall time only caps a hung run.
#include <signal.h>
#include <sys/types.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <vector>

#include <gtest/gtest.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpc.h>

#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

namespace {

// The pid of a ROS node, from its own slave API (getPid).
int nodePid(const std::string& node) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  if (!ros::master::execute("lookupNode", args, result, payload, false)) return -1;
  std::string host;
  std::uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port)) return -1;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue a, r;
  a[0] = ros::this_node::getName();
  if (!client.execute("getPid", a, r) || r.getType() != XmlRpc::XmlRpcValue::TypeArray || r.size() < 3)
    return -1;
  return static_cast<int>(r[2]);
}

bool isSafe(const rcbc::VehicleCommand& c) {
  return c.throttle == 0.0 && c.brake == 1.0 && c.steering == 0.0;
}

TEST(TorcsPolicyKilled, BridgeBrakesWhenThePolicyDies) {
  ros::NodeHandle nh;
  double timeout = 0.0;
  ASSERT_TRUE(nh.getParam("torcs_bridge/command_timeout", timeout));
  int pid = -1;
  for (int i = 0; i < 200 && pid <= 0; ++i, ros::WallDuration(0.1).sleep()) pid = nodePid("/policy");
  ASSERT_GT(pid, 0) << "cannot find policy_node's pid";

  std::mutex m;
  std::atomic<bool> killed{false};
  double kill_stamp = -1.0, kill_speed = 0.0, last_command_stamp = -1.0, last_stamp = 0.0;
  std::uint64_t commands = 0;
  ros::WallTime kill_wall = ros::WallTime::now();
  std::vector<std::pair<double, double>> speeds;  // (stamp, speed_x)
  std::vector<rcbc::VehicleCommand> applied;      // every applied action
  auto command_sub = nh.subscribe<rcbc::VehicleCommand>(
      "vehicle/command", 100000,
      [&](const rcbc::VehicleCommand::ConstPtr& c) {
        std::lock_guard<std::mutex> lock(m);
        ++commands;
        last_command_stamp = std::max(last_command_stamp, c->header.stamp.toSec());
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto applied_sub = nh.subscribe<rcbc::VehicleCommand>(
      "vehicle/applied_command", 100000,
      [&](const rcbc::VehicleCommand::ConstPtr& c) {
        std::lock_guard<std::mutex> lock(m);
        applied.push_back(*c);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  // Both connected before the states are subscribed: the race starts only then
  // (wait_for_subscribers 2: policy_node and this test), so nothing is missed.
  const ros::WallTime connect_by = ros::WallTime::now() + ros::WallDuration(30.0);
  while ((applied_sub.getNumPublishers() == 0 || command_sub.getNumPublishers() == 0) && ros::ok() &&
         ros::WallTime::now() < connect_by)
    ros::WallDuration(0.01).sleep();
  ASSERT_GT(applied_sub.getNumPublishers(), 0u) << "the bridge does not publish vehicle/applied_command";
  ASSERT_GT(command_sub.getNumPublishers(), 0u) << "policy_node does not publish vehicle/command";
  auto state_sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 100000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        last_stamp = s->header.stamp.toSec();
        speeds.emplace_back(last_stamp, s->speed_x);
        if (!killed && last_stamp >= 10.0 && s->speed_x > 12.0) {
          // Mid-drive and up to speed: the policy dies without a word. (On a loaded machine
          // this callback may lag behind the bridge; what counts below is the last command
          // the policy sent, whatever the simulated time of the kill.)
          kill_stamp = last_stamp;
          kill_speed = s->speed_x;
          ::kill(pid, SIGKILL);
          kill_wall = ros::WallTime::now();
          killed = true;
        }
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());

  // Watch until 6 s of simulated time have passed without a command after the kill. (The
  // bridge may go on waiting ~sync_command_wait per tick for the dead publisher until roscpp
  // drops it: about real time, so this takes seconds of wall time.)
  const double watch = 6.0;
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(45.0);
  auto watching = [&] {
    std::lock_guard<std::mutex> lock(m);
    const bool watched = killed && !speeds.empty() && speeds.back().first - last_command_stamp >= watch &&
                         !applied.empty() &&
                         applied.back().header.stamp.toSec() - last_command_stamp >= watch;
    return !watched && (killed || last_stamp < 120.0);
  };
  while (watching() && ros::ok() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  const double wall_s = (ros::WallTime::now() - kill_wall).toSec();
  std::lock_guard<std::mutex> lock(m);
  ASSERT_TRUE(killed) << "the policy never reached 12 m/s after 10 s (simulated " << last_stamp << " s)";
  // Its answers to the last ticks before the kill may be lost with its socket.
  ASSERT_GE(last_command_stamp, kill_stamp - 0.5) << "the policy had stopped answering before it was killed";
  const double t_last = last_command_stamp;  // the dead policy's last command (stamp of its state)
  ASSERT_GE(speeds.back().first - t_last, watch)
      << "commands went on, or the bridge stopped publishing, after the kill (last command " << t_last
      << " s, last state " << speeds.back().first << " s)";

  // The policy drove up to its last command: its actions were applied, not the watchdog's.
  std::size_t driven = 0;
  for (const auto& c : applied) {
    const double t = c.header.stamp.toSec() - t_last;
    if (t <= 0 && !isSafe(c)) ++driven;
    if (t <= 0 && t > -1.0)
      EXPECT_FALSE(isSafe(c)) << "the watchdog braked " << -t << " s before the last command";
  }
  EXPECT_GT(driven, 400u) << "the policy's commands were not what the car got";

  // After the last command the bridge got, that command holds for at most ~command_timeout,
  // then the safe action, for good. Its last command or two may never reach this test (the
  // killed socket is reset): 0.06 s of slack on top of the timeout and the watchdog's tick.
  double first_safe = -1.0;
  for (const auto& c : applied) {
    const double t = c.header.stamp.toSec() - t_last;
    if (t <= 0) continue;
    if (isSafe(c)) {
      if (first_safe < 0) first_safe = t;
    } else {
      EXPECT_LT(first_safe, 0.0) << "a driving action at +" << t << " s, after the watchdog braked";
    }
  }
  // Braked and centred until the car stands (full brake from ~20 m/s: about 2 s).
  double stand_time = -1.0;
  for (const auto& [t, v] : speeds)
    if (t > t_last && stand_time < 0 && std::abs(v) < 0.5) stand_time = t - t_last;
  std::printf(
      "policy_node killed at %.2f s of this test's view (%.1f m/s); its last command stamped %.2f s (%llu "
      "seen); "
      "the bridge braked %.3f s after it (timeout %.3f s); the car stood %.2f s after it; speed %.1f m/s at "
      "+%.1f s (%.1f s of wall time after the kill)\n",
      kill_stamp, kill_speed, t_last, static_cast<unsigned long long>(commands), first_safe, timeout,
      stand_time, speeds.back().second, speeds.back().first - t_last, wall_s);
  ASSERT_GE(first_safe, 0.0) << "the bridge never braked after the policy died";
  EXPECT_LE(first_safe, timeout + 0.02 + 0.06 + 1e-6) << "the dead policy's last command held too long";
  EXPECT_GE(stand_time, 0.0) << "the car still moves at " << speeds.back().second << " m/s " << watch
                             << " s after the policy died";
  EXPECT_LT(std::abs(speeds.back().second), 0.5);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "torcs_policy_killed_test");
  ros::AsyncSpinner spinner(3);
  spinner.start();
  return RUN_ALL_TESTS();
}
