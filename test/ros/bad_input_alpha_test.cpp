// rostest: ~set_alpha requests that must be refused with nothing changed, beyond those of
// trainer_invalid_alpha and policy_set_alpha.
#include <gtest/gtest.h>
#include <rcbc/PolicyStatus.h>
#include <ros/ros.h>

#include <cmath>
#include <limits>

#include "node_process.h"
#include "policy_test_checkpoints.h"
#include "rcbc/ros/policy_node.h"
#include "set_alpha_requests.h"
#include "trainer_status_recorder.h"

namespace {
const double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TEST(BadInputAlpha, TrainerRefusesAboveItsOwnMaximumAndAStringNeverReachesIt) {
  ros::NodeHandle nh;
  TrainerStatusRecorder recorder(nh);
  ASSERT_TRUE(ros::service::waitForService("/trainer/set_alpha", ros::Duration(30)));
  ASSERT_TRUE(recorder.waitFor([](const auto& s) { return !s.empty(); }, 30));
  auto r = callSetAlpha("/trainer/set_alpha", 0.9);  // within [0, 1] but above this node's ~alpha_max 0.8
  EXPECT_FALSE(r.response.success);
  EXPECT_NE(r.response.message.find("outside [0, 0.8] (~alpha_min, ~alpha_max)"), std::string::npos)
      << r.response.message;
  EXPECT_NE(r.response.message.find("alpha stays 0.6"), std::string::npos) << r.response.message;
  // A string for the float64 field: rosservice refuses it before anything is sent.
  {
    NodeProcess cli("rosservice", {"call", "/trainer/set_alpha", "--", "fast"},
                    "/tmp/rcbc_bad_input_alpha_cli.log");
    const auto status = cli.waitExit(30);
    ASSERT_TRUE(status);
    EXPECT_NE(exitCode(*status), 0) << cli.output();
  }
  double param = 0;
  ASSERT_TRUE(ros::param::get("/trainer/alpha", param));
  EXPECT_DOUBLE_EQ(param, 0.6);
  const unsigned after = recorder.lastIteration();
  ASSERT_TRUE(recorder.waitFor([&](const auto& s) { return s.back().iteration >= after + 2; }, 30));
  for (const auto& s : recorder.all()) EXPECT_DOUBLE_EQ(s.alpha, 0.6) << "iteration " << s.iteration;
  r = callSetAlpha("/trainer/set_alpha", 0.8);  // the maximum itself is accepted
  EXPECT_TRUE(r.response.success) << r.response.message;
}

TEST(BadInputAlpha, PolicyLibraryRefusesNonFiniteNegativeAndBeyondItsAlphas) {
  const std::string a4 = writeTorcsPolicy("bad_lib_a0.4.ckpt", 0.4, false, 4);
  const std::string a8 = writeTorcsPolicy("bad_lib_a0.8.ckpt", 0.8, false, 8);
  ros::NodeHandle priv("/policy_bad_library");
  priv.setParam("policy_library", std::vector<std::string>{a4, a8});
  priv.setParam("policy", a8);
  rcbc_ros::PolicyNode node(ros::NodeHandle(), priv);
  for (double bad : {std::nan(""), -0.5, kInf, -kInf, 0.95, 5.0, 0.1}) {
    const auto r = callSetAlpha("/policy_bad_library/set_alpha", bad);
    EXPECT_FALSE(r.response.success) << bad << ": " << r.response.message;
    EXPECT_DOUBLE_EQ(r.response.previous, 0.8);
    EXPECT_NE(r.response.message.find("alpha stays 0.8"), std::string::npos) << r.response.message;
    EXPECT_EQ(node.active().path, a8);
    EXPECT_DOUBLE_EQ(node.alpha(), 0.8);
  }
  const auto msg =
      ros::topic::waitForMessage<rcbc::PolicyStatus>("/policy_bad_library/status", ros::Duration(10));
  ASSERT_TRUE(msg);
  EXPECT_EQ(msg->policy_id, a8);
  EXPECT_DOUBLE_EQ(msg->alpha, 0.8);
  // Within the library's range the nearest entry is still taken.
  const auto ok = callSetAlpha("/policy_bad_library/set_alpha", 0.5);
  EXPECT_TRUE(ok.response.success) << ok.response.message;
  EXPECT_EQ(node.active().path, a4);
}

TEST(BadInputAlpha, FixedAlphaPolicyRefusesNonFiniteNegativeAndOtherAlphas) {
  const std::string path = writeTorcsPolicy("bad_fixed.ckpt", 0.7, false, 5);
  ros::NodeHandle priv("/policy_bad_fixed");
  priv.setParam("policy", path);
  rcbc_ros::PolicyNode node(ros::NodeHandle(), priv);
  for (double bad : {std::nan(""), -1.0, kInf, 1e9}) {
    const auto r = callSetAlpha("/policy_bad_fixed/set_alpha", bad);
    EXPECT_FALSE(r.response.success) << bad;
    EXPECT_DOUBLE_EQ(r.response.previous, 0.7);
    EXPECT_FALSE(r.response.message.empty());
    EXPECT_DOUBLE_EQ(node.alpha(), 0.7);
    EXPECT_DOUBLE_EQ(node.active().policy.alpha(), 0.7);
  }
}

TEST(BadInputAlpha, AlphaConditionedPolicyRefusesInfinity) {
  const std::string path = writeTorcsPolicy("bad_conditioned.ckpt", 0.6, true, 3, "0.4,0.6,0.8");
  ros::NodeHandle priv("/policy_bad_conditioned");
  priv.setParam("policy", path);
  rcbc_ros::PolicyNode node(ros::NodeHandle(), priv);
  for (double bad : {kInf, -kInf, 0.81}) {
    const auto r = callSetAlpha("/policy_bad_conditioned/set_alpha", bad);
    EXPECT_FALSE(r.response.success) << bad;
    EXPECT_NE(r.response.message.find("alpha stays 0.6"), std::string::npos) << r.response.message;
    EXPECT_DOUBLE_EQ(node.active().policy.alpha(), 0.6);
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "bad_input_alpha_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
