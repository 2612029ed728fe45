#pragma once
// RolloutWorkerNode (rollout_worker_node): collects slices of trainer_node's iterations on its
// own env, in another process or on another host. It joins the trainer T (~trainer_name) through
// T/join_rollout, then for every T/policy broadcast that lists it takes the parameters and
// normaliser statistics, collects its steps with the streams of its slot
// (rcbc::rl::SliceCollector) and publishes them on T/rollout in batches tagged with the policy
// version. A broadcast that leaves it out (it was dropped: too slow, or restarted) or comes from
// a new trainer process makes it join again. Callbacks run one at a time (ros::spin); a
// collection blocks the next broadcast, which is what the trainer's ~worker_timeout is for.
#include <cstdint>
#include <memory>
#include <string>

#include <ros/ros.h>

#include <rcbc/PolicyBroadcast.h>

#include "rcbc/envs/env.h"
#include "rcbc/envs/env_factory.h"
#include "rcbc/rl/rollout_collector.h"

namespace rcbc_ros {

struct RolloutWorkerParameters {
  int index = -1;                        // ~index (required): 0 .. the trainer's ~remote_workers - 1
  std::string trainer_name = "trainer";  // ~trainer_name: the trainer node (its topics and service)
  std::string env = "gridworld";         // ~env, ~env_options: as the trainer's (torcs: its own port)
  rcbc::envs::EnvOptions env_options;
  std::string package_dir;  // ~package_dir: base of relative paths
  int batch_steps = 1024;   // ~batch_steps: steps per RolloutBatch message
};

RolloutWorkerParameters readRolloutWorkerParameters(const ros::NodeHandle& nh);

class RolloutWorkerNode {
 public:
  // Reads the parameters and builds the env; std::invalid_argument naming the parameter.
  RolloutWorkerNode(ros::NodeHandle nh, ros::NodeHandle private_nh);
  // Joins, then collects until ROS shuts down. std::runtime_error when the trainer refuses it
  // for good (index out of range, another env).
  void run();
  long long slicesSent() const { return slices_sent_; }

 private:
  // Blocks until the trainer accepted this worker (true) or ROS shut down (false).
  bool join();
  void policyCallback(const rcbc::PolicyBroadcast::ConstPtr& msg);

  ros::NodeHandle nh_, private_nh_;
  RolloutWorkerParameters params_;
  std::unique_ptr<rcbc::envs::Env> env_;
  ros::Publisher rollout_pub_;
  ros::Subscriber policy_sub_;
  ros::ServiceClient join_client_;
  bool joined_ = false;
  std::uint64_t session_ = 0, first_version_ = 0;
  std::unique_ptr<rcbc::rl::Policy> policy_;
  std::unique_ptr<rcbc::rl::SliceCollector> collector_;
  rcbc::rl::RolloutSlice slice_;
  long long slices_sent_ = 0;
};

}  // namespace rcbc_ros
