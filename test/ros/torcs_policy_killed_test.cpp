// rostest: policy_node is killed (SIGKILL) while it drives; the bridge brakes within
// ~command_timeout of simulated time after the kill (plus slack), keeps the safe action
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
  std::vector<std::pair<double, double>> speeds;  // (stamp, speed_x) from the kill on
  std::vector<rcbc::VehicleCommand> applied;      // every applied action
  auto state_sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 100000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        last_stamp = s->header.stamp.toSec();
        if (!killed && last_stamp >= 10.0 && s->speed_x > 12.0) {
          // Mid-drive and up to speed: the policy dies without a word.
          kill_stamp = last_stamp;
          kill_speed = s->speed_x;
          ::kill(pid, SIGKILL);
          killed = true;
        }
        if (killed) speeds.emplace_back(last_stamp, s->speed_x);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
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

  // Watch 10 s of simulated time after the kill.
  const double watch = 10.0;
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(45.0);
  auto watching = [&] {
    std::lock_guard<std::mutex> lock(m);
    const bool watched = killed && !speeds.empty() && speeds.back().first - kill_stamp >= watch &&
                         !applied.empty() && applied.back().header.stamp.toSec() - kill_stamp >= watch;
    return !watched && (killed || last_stamp < 120.0);
  };
  while (watching() && ros::ok() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  std::lock_guard<std::mutex> lock(m);
  ASSERT_TRUE(killed) << "the policy never reached 12 m/s after 10 s (simulated " << last_stamp << " s)";
  ASSERT_GE(last_command_stamp, 0.0) << "no command from policy_node seen";
  ASSERT_FALSE(speeds.empty());
  ASSERT_GE(speeds.back().first - kill_stamp, watch) << "the bridge stopped publishing after the kill";

  // The policy drove up to the kill: its actions were applied (not the watchdog's).
  std::size_t driven = 0;
  for (const auto& c : applied)
    if (c.header.stamp.toSec() <= last_command_stamp && !isSafe(c)) ++driven;
  EXPECT_GT(driven, 100u) << "the policy's commands were not what the car got";
  EXPECT_GE(last_command_stamp, kill_stamp - 0.1) << "the policy had stopped answering before it was killed";

  // Up to the kill the car got driving actions; after it, the last command the bridge got
  // holds for at most ~command_timeout, then the safe action, for good. The policy may still
  // answer a tick or two after the signal is sent, and its last answers may miss their tick on
  // a loaded machine: 0.1 s of slack on top of the timeout and the one tick of the watchdog.
  double first_safe = -1.0;
  for (const auto& c : applied) {
    const double t = c.header.stamp.toSec() - kill_stamp;
    if (t <= 0) {
      if (t > -1.0) EXPECT_FALSE(isSafe(c)) << "the watchdog braked at " << t << " s, before the kill";
      continue;
    }
    if (isSafe(c)) {
      if (first_safe < 0) first_safe = t;
    } else {
      EXPECT_LT(first_safe, 0.0) << "a driving action at +" << t << " s, after the watchdog braked";
    }
  }
  std::printf(
      "policy_node killed at %.2f s (%.1f m/s; %llu commands seen, the last stamped %.2f s); the bridge "
      "braked "
      "%.3f s after the kill (timeout %.3f s); speed %.1f m/s at +%.1f s\n",
      kill_stamp, kill_speed, static_cast<unsigned long long>(commands), last_command_stamp, first_safe,
      timeout, speeds.back().second, speeds.back().first - kill_stamp);
  ASSERT_GE(first_safe, 0.0) << "the bridge never braked after the policy died";
  EXPECT_LE(first_safe, timeout + 0.02 + 0.1 + 1e-6) << "the dead policy's last command held too long";
  // Braked and centred until the car stands (full brake from ~15 m/s: a few seconds).
  double stand_time = -1.0;
  for (const auto& [t, v] : speeds)
    if (stand_time < 0 && std::abs(v) < 0.5) stand_time = t - kill_stamp;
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
