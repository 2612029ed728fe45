// rostest: PolicyNode (the class policy_node runs) refuses a checkpoint of another env, naming
// the file, its spec and the spec of the vehicle topics; a TORCS-spec checkpoint starts.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include "policy_test_checkpoints.h"
#include "rcbc/ros/policy_node.h"

TEST(PolicyMismatch, AnotherEnvsCheckpointIsAClearErrorAtStart) {
  const std::string path = writePendulumCheckpoint("pendulum.ckpt");
  ros::NodeHandle priv("/policy_mismatch");
  priv.setParam("policy", path);
  try {
    rcbc_ros::PolicyNode node(ros::NodeHandle(), priv);
    FAIL() << "a pendulum checkpoint was accepted for driving";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find("env 'InvertedPendulum-v4'"), std::string::npos) << m;
    EXPECT_NE(m.find("4 observation values"), std::string::npos) << m;
    EXPECT_NE(m.find("box action of 1 values"), std::string::npos) << m;
    EXPECT_NE(m.find("29-value TorcsEnv observation"), std::string::npos) << m;
    EXPECT_NE(m.find("3 values (steering, throttle, brake)"), std::string::npos) << m;
  }
}

TEST(PolicyMismatch, AMissingCheckpointIsAnErrorNamingIt) {
  ros::NodeHandle priv("/policy_missing");
  priv.setParam("policy", "/nonexistent/rcbc_policy.ckpt");
  try {
    rcbc_ros::PolicyNode node(ros::NodeHandle(), priv);
    FAIL() << "a missing checkpoint was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rcbc_policy.ckpt"), std::string::npos) << e.what();
  }
}

TEST(PolicyMismatch, ATorcsCheckpointStarts) {
  const std::string path = writeTorcsPolicy("torcs.ckpt", 0.8, false, 7);
  ros::NodeHandle priv("/policy_fits");
  priv.setParam("policy", path);
  rcbc_ros::PolicyNode node(ros::NodeHandle(), priv);
  EXPECT_EQ(node.active().path, path);
  EXPECT_DOUBLE_EQ(node.alpha(), 0.8);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "policy_mismatch_test");
  return RUN_ALL_TESTS();
}
