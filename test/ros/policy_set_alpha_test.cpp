// rostest: /<policy>/set_alpha through roscore for the three kinds of checkpoint.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/PolicyStatus.h>

#include <cmath>

#include "policy_test_checkpoints.h"
#include "rcbc/ros/policy_node.h"
#include "set_alpha_requests.h"

namespace {

rcbc::PolicyStatus latestStatus(const std::string& topic) {
  const auto msg = ros::topic::waitForMessage<rcbc::PolicyStatus>(topic, ros::Duration(10));
  EXPECT_TRUE(msg) << topic;
  return msg ? *msg : rcbc::PolicyStatus();
}
}  // namespace

TEST(PolicySetAlpha, AlphaConditionedSwitchesAtOnce) {
  const std::string path = writeTorcsPolicy("conditioned.ckpt", 0.8, true, 3, "0.4,0.6,0.8");
  ros::NodeHandle priv("/policy_conditioned");
  priv.setParam("policy", path);
  rcbc_ros::PolicyNode node(ros::NodeHandle(), priv);
  EXPECT_DOUBLE_EQ(node.alpha(), 0.8);
  auto r = callSetAlpha("/policy_conditioned/set_alpha", 0.5);
  EXPECT_TRUE(r.response.success) << r.response.message;
  EXPECT_DOUBLE_EQ(r.response.previous, 0.8);
  EXPECT_DOUBLE_EQ(node.alpha(), 0.5);
  EXPECT_DOUBLE_EQ(node.active().policy.alpha(), 0.5);  // fed to the network from the next state
  EXPECT_DOUBLE_EQ(latestStatus("/policy_conditioned/status").alpha, 0.5);
  // Outside the trained alphas, or not finite: refused, nothing changes.
  for (double bad : {0.95, std::nan(""), -1.0}) {
    r = callSetAlpha("/policy_conditioned/set_alpha", bad);
    EXPECT_FALSE(r.response.success) << bad;
    EXPECT_NE(r.response.message.find("stays 0.5"), std::string::npos) << r.response.message;
    EXPECT_DOUBLE_EQ(node.alpha(), 0.5);
  }
}

TEST(PolicySetAlpha, LibraryTakesTheNearestTrainedAlphaAndSaysSo) {
  const std::string a4 = writeTorcsPolicy("lib_a0.4.ckpt", 0.4, false, 4);
  const std::string a6 = writeTorcsPolicy("lib_a0.6.ckpt", 0.6, false, 6);
  const std::string a8 = writeTorcsPolicy("lib_a0.8.ckpt", 0.8, false, 8);
  ros::NodeHandle priv("/policy_library");
  priv.setParam("policy_library", std::vector<std::string>{a4, a6, a8});
  priv.setParam("policy", a8);
  rcbc_ros::PolicyNode node(ros::NodeHandle(), priv);
  EXPECT_EQ(node.active().path, a8);
  const auto r = callSetAlpha("/policy_library/set_alpha", 0.55);
  EXPECT_TRUE(r.response.success) << r.response.message;
  EXPECT_DOUBLE_EQ(r.response.previous, 0.8);
  EXPECT_EQ(node.active().path, a6);
  EXPECT_DOUBLE_EQ(node.alpha(), 0.6);
  EXPECT_NE(r.response.message.find("nearest trained alpha"), std::string::npos) << r.response.message;
  EXPECT_NE(r.response.message.find("is 0.6"), std::string::npos) << r.response.message;
  EXPECT_NE(r.response.message.find(a6), std::string::npos) << r.response.message;
  const auto status = latestStatus("/policy_library/status");
  EXPECT_EQ(status.policy_id, a6);
  EXPECT_EQ(status.available_alphas, (std::vector<double>{0.4, 0.6, 0.8}));
}

TEST(PolicySetAlpha, FixedAlphaRefusesNamingItsAlpha) {
  const std::string path = writeTorcsPolicy("fixed.ckpt", 0.7, false, 5);
  ros::NodeHandle priv("/policy_fixed");
  priv.setParam("policy", path);
  rcbc_ros::PolicyNode node(ros::NodeHandle(), priv);
  auto r = callSetAlpha("/policy_fixed/set_alpha", 0.5);
  EXPECT_FALSE(r.response.success);
  EXPECT_DOUBLE_EQ(r.response.previous, 0.7);
  EXPECT_NE(r.response.message.find("trained for alpha 0.7"), std::string::npos) << r.response.message;
  EXPECT_DOUBLE_EQ(node.alpha(), 0.7);
  EXPECT_EQ(node.active().path, path);
  r = callSetAlpha("/policy_fixed/set_alpha", 0.7);  // its own alpha: nothing to change, but fine
  EXPECT_TRUE(r.response.success) << r.response.message;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "policy_set_alpha_test");
  ros::AsyncSpinner spinner(
      1);  // serves the node under test (one at a time, as ros::spin) while this thread calls it
  spinner.start();
  return RUN_ALL_TESTS();
}
