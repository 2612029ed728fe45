// rostest: PolicyNode answers each vehicle/state with one vehicle/command (through roscore),
// stamped like the state, in range, and equal to the policy's deterministic action; a
// malformed state is answered with a brake command.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/PolicyStatus.h>
#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

#include <map>
#include <mutex>

#include "policy_test_checkpoints.h"
#include "rcbc/ros/policy_node.h"
#include "rcbc/ros/vehicle_conversions.h"

namespace {
rcbc::VehicleState state(int k) {
  rcbc::VehicleState s;
  s.header.stamp = ros::Time(10.0 + 0.02 * k);
  s.tick = k;
  s.angle = 0.05 * std::sin(0.1 * k);
  s.track_position = 0.3 * std::cos(0.07 * k);
  s.speed_x = 5.0 + 0.1 * k;
  s.track_edges.assign(19, 40.0 + k % 7);
  s.wheel_spin.assign(4, 20.0 + 0.1 * k);
  s.rpm = 3000 + 10 * k;
  s.gear = 1 + k % 3;
  return s;
}
}  // namespace

TEST(PolicyAnswers, OneCommandPerStateWithItsStamp) {
  const std::string path = writeTorcsPolicy("answers.ckpt", 0.8, false, 11);
  ros::NodeHandle nh;
  ros::NodeHandle priv("/policy");
  priv.setParam("policy", path);
  rcbc_ros::PolicyNode node(nh, priv);

  std::mutex mutex;
  std::map<double, std::vector<rcbc::VehicleCommand>> answers;  // state stamp -> commands
  const boost::function<void(const rcbc::VehicleCommand::ConstPtr&)> on_command =
      [&](const rcbc::VehicleCommand::ConstPtr& c) {
        std::lock_guard<std::mutex> lock(mutex);
        answers[c->header.stamp.toSec()].push_back(*c);
      };
  ros::Subscriber sub = nh.subscribe<rcbc::VehicleCommand>("vehicle/command", 1000, on_command);
  ros::Publisher pub = nh.advertise<rcbc::VehicleState>("vehicle/state", 1000);
  const ros::WallTime wait_end = ros::WallTime::now() + ros::WallDuration(10);
  while ((pub.getNumSubscribers() == 0 || sub.getNumPublishers() == 0) && ros::WallTime::now() < wait_end)
    ros::WallDuration(0.01).sleep();
  ASSERT_GT(pub.getNumSubscribers(), 0u);

  auto total = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    std::size_t t = 0;
    for (const auto& [stamp, list] : answers) t += list.size();
    return t;
  };
  // Lock-step, as the bridge drives it: the next state once the last one is answered. (Published
  // 1 ms apart, states beyond the node's subscriber queue were dropped whenever the shared
  // spinner stalled for ~10 ms: 266 of 300 answered once in CI.)
  const int n = 300;
  for (int k = 0; k < n; ++k) {
    auto s = state(k);
    if (k == 150) s.track_edges.resize(3);  // malformed: answered with the brake
    pub.publish(s);
    const ros::WallTime answer_end = ros::WallTime::now() + ros::WallDuration(2);
    while (total() < static_cast<std::size_t>(k + 1) && ros::WallTime::now() < answer_end)
      ros::WallDuration(0.0005).sleep();
    ASSERT_GE(total(), static_cast<std::size_t>(k + 1)) << "state " << k << " got no command within 2 s";
  }
  ros::WallDuration(0.3).sleep();  // any extra command would arrive by now

  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(answers.size(), static_cast<std::size_t>(n));
  const rcbc::rl::Policy reference = rcbc_ros::loadVehiclePolicy(path).policy;
  for (int k = 0; k < n; ++k) {
    const auto s = state(k);
    const auto it = answers.find(s.header.stamp.toSec());
    ASSERT_NE(it, answers.end()) << "state " << k << " got no command";
    ASSERT_EQ(it->second.size(), 1u) << "state " << k;
    const auto& c = it->second.front();
    if (k == 150) {
      EXPECT_DOUBLE_EQ(c.brake, 1.0);
      EXPECT_DOUBLE_EQ(c.throttle, 0.0);
      EXPECT_DOUBLE_EQ(c.steering, 0.0);
      continue;
    }
    Eigen::VectorXd obs(rcbc::envs::kTorcsObservationSize);
    rcbc::envs::torcsObservation(rcbc_ros::fromMsg(s), obs.data());
    const Eigen::VectorXd a = reference.actDeterministic(obs);
    EXPECT_DOUBLE_EQ(c.steering, a[0]) << "state " << k;
    EXPECT_DOUBLE_EQ(c.throttle, a[1]) << "state " << k;
    EXPECT_DOUBLE_EQ(c.brake, a[2]) << "state " << k;
    EXPECT_GE(c.steering, -1.0);
    EXPECT_LE(c.steering, 1.0);
    EXPECT_EQ(c.gear, 0) << "the bridge's gearbox shifts (the one TorcsEnv trained with)";
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "policy_answers_test");
  ros::AsyncSpinner spinner(1);  // PolicyNode's callbacks, one at a time as under ros::spin
  spinner.start();
  return RUN_ALL_TESTS();
}
