// rostest: on a running car, /policy/set_alpha with an alpha-conditioned checkpoint
// changes policy_node's commands from the next vehicle/state on. Every command is matched to
// the state it answers (same stamp) and recomputed here with the same checkpoint at the old
// and at the new alpha, so the test sees which alpha produced it.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/SetAlpha.h>
#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <vector>

#include "policy_test_checkpoints.h"
#include "rcbc/envs/torcs_env.h"
#include "rcbc/ros/vehicle_conversions.h"

namespace {

constexpr double kOldAlpha = 0.8, kNewAlpha = 0.2;
constexpr double kControlPeriod = 0.02;  // s of simulated time (TORCS's 50 Hz robot tick)

struct Recorded {
  std::mutex m;
  std::map<double, rcbc::VehicleState> states;  // by stamp
  std::vector<rcbc::VehicleCommand> commands;
  double last_state_stamp = -1.0;
};

Eigen::Vector3d commandVector(const rcbc::VehicleCommand& c) { return {c.steering, c.throttle, c.brake}; }

}  // namespace

TEST(PolicyAlphaLive, SetAlphaChangesCommandsFromTheNextState) {
  ros::NodeHandle nh, priv("~");
  std::string path;
  ASSERT_TRUE(priv.getParam("checkpoint", path));
  // An alpha-conditioned TORCS-spec policy (metadata as Trainer::save writes it), moved into
  // place atomically: policy_node starts as soon as the file exists.
  const std::string made = writeTorcsPolicy("alpha_live.ckpt", kOldAlpha, true, 11, "0.2,0.4,0.6,0.8,1");
  std::filesystem::rename(made, path);
  auto old_policy = rcbc::rl::Policy::loadFile(path), new_policy = old_policy;
  old_policy.setAlpha(kOldAlpha);
  new_policy.setAlpha(kNewAlpha);

  Recorded rec;
  auto state_sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 100000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(rec.m);
        rec.states[s->header.stamp.toSec()] = *s;
        rec.last_state_stamp = s->header.stamp.toSec();
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto command_sub = nh.subscribe<rcbc::VehicleCommand>(
      "vehicle/command", 100000,
      [&](const rcbc::VehicleCommand::ConstPtr& c) {
        std::lock_guard<std::mutex> lock(rec.m);
        rec.commands.push_back(*c);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::AsyncSpinner spinner(1);
  spinner.start();

  auto commandsSoFar = [&] {
    std::lock_guard<std::mutex> lock(rec.m);
    return rec.commands.size();
  };
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(60.0);
  while (commandsSoFar() < 200 && ros::ok() && ros::WallTime::now() < give_up)
    ros::WallDuration(0.01).sleep();
  ASSERT_GE(commandsSoFar(), 200u) << "policy_node did not drive (no commands)";

  double stamp_before = 0.0, stamp_after = 0.0;
  {
    std::lock_guard<std::mutex> lock(rec.m);
    stamp_before = rec.last_state_stamp;
  }
  rcbc::SetAlpha srv;
  srv.request.alpha = kNewAlpha;
  const ros::WallTime call_start = ros::WallTime::now();
  ASSERT_TRUE(ros::service::call("/policy/set_alpha", srv));
  const double call_seconds = (ros::WallTime::now() - call_start).toSec();
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_DOUBLE_EQ(srv.response.previous, kOldAlpha);
  {
    std::lock_guard<std::mutex> lock(rec.m);
    stamp_after = rec.last_state_stamp;
  }
  const std::size_t wanted = commandsSoFar() + 200;
  while (commandsSoFar() < wanted && ros::ok() && ros::WallTime::now() < give_up)
    ros::WallDuration(0.01).sleep();
  spinner.stop();
  std::lock_guard<std::mutex> lock(rec.m);
  ASSERT_GE(rec.commands.size(), wanted) << "policy_node stopped answering after set_alpha";

  int old_before = 0, new_after = 0, between = 0, matched = 0;
  double first_new_stamp = -1.0, smallest_difference = 1e9;
  for (const auto& c : rec.commands) {
    const double t = c.header.stamp.toSec();
    const auto s = rec.states.find(t);
    ASSERT_NE(s, rec.states.end()) << "a command answers no state (stamp " << t << ")";
    Eigen::VectorXd obs(rcbc::envs::kTorcsObservationSize);
    rcbc::envs::torcsObservation(rcbc_ros::fromMsg(s->second), obs.data());
    const Eigen::Vector3d a_old = old_policy.actDeterministic(obs), a_new = new_policy.actDeterministic(obs);
    const Eigen::Vector3d got = commandVector(c);
    const double d_old = (got - a_old).cwiseAbs().maxCoeff(), d_new = (got - a_new).cwiseAbs().maxCoeff();
    smallest_difference = std::min(smallest_difference, (a_old - a_new).cwiseAbs().maxCoeff());
    const bool is_old = d_old < 1e-9, is_new = d_new < 1e-9;
    ASSERT_TRUE(is_old || is_new) << "command at " << t << " is neither alpha's action (off by " << d_old
                                  << " / " << d_new << ")";
    ++matched;
    if (t <= stamp_before) {
      EXPECT_TRUE(is_old) << "state " << t << " (before the call) was answered with the new alpha";
      old_before += is_old;
    } else if (t > stamp_after) {
      EXPECT_TRUE(is_new) << "state " << t << " (after set_alpha returned at " << stamp_after
                          << ") was answered with the old alpha";
      new_after += is_new;
    } else {
      ++between;
    }
    if (is_new && !is_old && first_new_stamp < 0) first_new_stamp = t;
  }
  // The two alphas must give distinguishable actions, or the test could not see a change.
  EXPECT_GT(smallest_difference, 1e-6);
  ASSERT_GT(first_new_stamp, 0.0) << "no command was computed with the new alpha";
  std::printf(
      "set_alpha %.1f -> %.1f took %.2f ms wall; %d commands matched: %d old before the call, %d during it "
      "(sim %.2f..%.2f s), %d new after; first new-alpha command answers the state at %.2f s (%.3f s after "
      "the "
      "last state before the reply)\n",
      kOldAlpha, kNewAlpha, call_seconds * 1e3, matched, old_before, between, stamp_before, stamp_after,
      new_after, first_new_stamp, first_new_stamp - stamp_after);
  // From the next state on: within one control period of simulated time after the reply.
  EXPECT_LE(first_new_stamp - stamp_after, kControlPeriod + 1e-6);
  EXPECT_GT(old_before, 100);
  EXPECT_GT(new_after, 100);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "policy_alpha_live_test");
  return RUN_ALL_TESTS();
}
