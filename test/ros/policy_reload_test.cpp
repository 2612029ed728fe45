// rostest: PolicyNode hot reload through roscore (announcement topic and ~reload).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>

#include <rcbc/PolicyStatus.h>

#include <mutex>

#include "policy_test_checkpoints.h"
#include "rcbc/ros/policy_node.h"
#include "wait_until.h"

TEST(PolicyReload, AnnouncedCheckpointIsDrivenWithAndABadOneIsIgnored) {
  const std::string first = writeTorcsPolicy("first.ckpt", 0.8, false, 1);
  const std::string second = writeTorcsPolicy("second.ckpt", 0.6, false, 2);
  const std::string pendulum = writePendulumCheckpoint("pendulum_reload.ckpt");
  ros::NodeHandle nh;
  ros::NodeHandle priv("/policy");
  priv.setParam("policy", first);
  priv.setParam("checkpoint_topic", "/trainer/checkpoint");
  rcbc_ros::PolicyNode node(nh, priv);
  // The node's own ~status says what it drives with (reading node.active() from this thread
  // while its callbacks may switch it would race).
  std::mutex mutex;
  std::string driving;
  const boost::function<void(const rcbc::PolicyStatus::ConstPtr&)> on_status =
      [&](const rcbc::PolicyStatus::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(mutex);
        driving = s->policy_id;
      };
  ros::Subscriber status = nh.subscribe<rcbc::PolicyStatus>("/policy/status", 10, on_status);
  auto current = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return driving;
  };
  ASSERT_TRUE(waitUntil([&] { return current() == first; }, 10)) << current();
  ros::Publisher announce = nh.advertise<std_msgs::String>("/trainer/checkpoint", 1, true);
  std_msgs::String msg;
  msg.data = second;
  announce.publish(msg);
  ASSERT_TRUE(waitUntil([&] { return current() == second; }, 10)) << current();

  msg.data = pendulum;  // wrong spec: logged, the second policy keeps driving
  announce.publish(msg);
  ros::WallDuration(1.0).sleep();
  EXPECT_EQ(current(), second);

  // ~reload reads the file in use again: overwrite it with other weights, reload, compare.
  Eigen::VectorXd obs = Eigen::VectorXd::Constant(rcbc::envs::kTorcsObservationSize, 0.3);
  // Serialised with the node's callbacks by a service round trip (reload of the same file).
  std_srvs::Trigger sync;
  ASSERT_TRUE(ros::service::call("/policy/reload", sync));
  EXPECT_DOUBLE_EQ(node.alpha(), 0.6);
  const Eigen::VectorXd before = node.active().policy.actDeterministic(obs);
  writeTorcsPolicy("second.ckpt", 0.6, false, 99);
  std_srvs::Trigger trigger;
  ASSERT_TRUE(ros::service::call("/policy/reload", trigger));
  EXPECT_TRUE(trigger.response.success) << trigger.response.message;
  const Eigen::VectorXd after = node.active().policy.actDeterministic(obs);
  EXPECT_FALSE(before.isApprox(after)) << "the reloaded weights act like the old ones";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "policy_reload_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
