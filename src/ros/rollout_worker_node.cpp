#include "rcbc/ros/rollout_worker_node.h"

#include <rcbc/JoinRollout.h>
#include <rcbc/RolloutBatch.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "rcbc/ros/private_parameters.h"
#include "rcbc/ros/rollout_messages.h"
#include "rcbc/ros/trainer_node.h"

namespace rcbc_ros {

RolloutWorkerParameters readRolloutWorkerParameters(const ros::NodeHandle& nh) {
  RolloutWorkerParameters p;
  if (!nh.hasParam("index"))
    throw std::invalid_argument(
        "parameter " + nh.resolveName("index") +
        " is not set: give each worker its index, 0 .. the trainer's ~remote_workers - 1");
  readInRange(nh, "index", p.index, 0, 1023, "", "the launch file");
  p.trainer_name = readParameter(nh, "trainer_name", p.trainer_name);
  p.env = readParameter(nh, "env", p.env);
  p.env_options = readEnvOptions(nh);
  p.package_dir = readParameter(nh, "package_dir", std::string());
  if (p.package_dir.empty()) {
    const char* dir = std::getenv("RCBC_PACKAGE_DIR");
    p.package_dir = dir ? dir : std::filesystem::current_path().string();
  }
  readInRange(nh, "batch_steps", p.batch_steps, 1, 1 << 20, "steps", "the launch file");
  return p;
}

RolloutWorkerNode::RolloutWorkerNode(ros::NodeHandle nh, ros::NodeHandle private_nh)
    : nh_(std::move(nh)),
      private_nh_(std::move(private_nh)),
      params_(readRolloutWorkerParameters(private_nh_)) {
  try {
    env_ = rcbc::envs::makeEnv(params_.env, params_.env_options, params_.package_dir);
  } catch (const std::exception& e) {
    throw std::invalid_argument("parameter " + private_nh_.resolveName("env") + " / " +
                                private_nh_.resolveName("env_options") + ": " + e.what());
  }
  const std::string trainer = nh_.resolveName(params_.trainer_name);
  // Enough queue for every batch of a slice: they are published in one burst.
  rollout_pub_ = nh_.advertise<rcbc::RolloutBatch>(trainer + "/rollout", 1000);
  join_client_ = nh_.serviceClient<rcbc::JoinRollout>(trainer + "/join_rollout");
  policy_sub_ = nh_.subscribe(trainer + "/policy", 1, &RolloutWorkerNode::policyCallback, this,
                              ros::TransportHints().tcpNoDelay());
}

bool RolloutWorkerNode::join() {
  joined_ = false;
  rcbc::JoinRollout srv;
  srv.request.worker = params_.index;
  srv.request.env = env_->name();
  srv.request.observation_size = env_->observationSpace().size;
  srv.request.action_size = env_->actionSpace().vectorSize();
  bool waiting_logged = false;
  while (ros::ok()) {
    if (!join_client_.waitForExistence(ros::Duration(1.0))) {
      if (!waiting_logged)
        ROS_INFO("rollout_worker %d: waiting for %s", params_.index, join_client_.getService().c_str());
      waiting_logged = true;
      continue;
    }
    if (!join_client_.call(srv)) {
      ros::WallDuration(0.5).sleep();
      continue;
    }
    if (!srv.response.accepted) {
      if (srv.response.message.find("try again") != std::string::npos) {
        ros::WallDuration(0.5).sleep();
        continue;
      }
      throw std::runtime_error("the trainer refused this worker: " + srv.response.message);
    }
    const auto& r = srv.response;
    policy_ = std::make_unique<rcbc::rl::Policy>(policyFromLayout(r.policy_layout));
    collector_ = std::make_unique<rcbc::rl::SliceCollector>(*env_, r.seed, r.slot, r.num_slots, r.gamma,
                                                            r.max_episode_steps);
    session_ = r.session;
    first_version_ = r.first_version;
    joined_ = true;
    ROS_INFO("rollout_worker %d: joined %s as slot %d of %d, collecting from policy version %llu",
             params_.index, nh_.resolveName(params_.trainer_name).c_str(), r.slot, r.num_slots,
             static_cast<unsigned long long>(r.first_version));
    return true;
  }
  return false;
}

void RolloutWorkerNode::policyCallback(const rcbc::PolicyBroadcast::ConstPtr& msg) {
  if (joined_ && msg->session != session_) {
    ROS_INFO("rollout_worker %d: a new trainer process; joining it", params_.index);
    joined_ = false;
  }
  if (!joined_) {
    join();
    return;  // a broadcast older than the join is not for this worker
  }
  if (msg->version < first_version_) return;
  const auto it = std::find(msg->workers.begin(), msg->workers.end(), params_.index);
  if (it == msg->workers.end()) {
    ROS_WARN("rollout_worker %d: left out of policy version %llu (dropped by the trainer); joining again",
             params_.index, static_cast<unsigned long long>(msg->version));
    join();
    return;
  }
  const std::size_t k = static_cast<std::size_t>(it - msg->workers.begin());
  if (k >= msg->slice_begin.size() || k >= msg->slice_end.size() ||
      msg->slice_end[k] <= msg->slice_begin[k]) {
    ROS_ERROR("rollout_worker %d: policy version %llu has no valid slice for this worker", params_.index,
              static_cast<unsigned long long>(msg->version));
    return;
  }
  try {
    applyPolicyState(*msg, *policy_);
    slice_.reset(msg->slice_begin[k], msg->slice_end[k], policy_->inputSize(), policy_->actionSize(),
                 policy_->observationSize(), env_->metricNames().size(), false);
    rcbc::rl::CollectionHooks hooks;
    hooks.record_observation_states = msg->record_observation_states;
    collector_->collect(*policy_, msg->alpha, hooks, nullptr, true, slice_);
  } catch (const std::exception& e) {
    // No answer: the trainer's own envs collect this slice after its ~worker_timeout.
    ROS_ERROR("rollout_worker %d: collecting for policy version %llu failed: %s", params_.index,
              static_cast<unsigned long long>(msg->version), e.what());
    collector_->abandonEpisode();
    return;
  }
  // A batch published before the trainer's subscription has connected would be lost.
  for (int i = 0; i < 100 && rollout_pub_.getNumSubscribers() == 0 && ros::ok(); ++i)
    ros::WallDuration(0.05).sleep();
  for (rcbc::RolloutBatch& batch : sliceBatches(slice_, params_.batch_steps)) {
    batch.header.stamp = ros::Time::now();
    batch.session = session_;
    batch.version = msg->version;
    batch.worker = params_.index;
    rollout_pub_.publish(batch);
  }
  ++slices_sent_;
}

void RolloutWorkerNode::run() {
  if (!join()) return;
  ros::spin();
}

}  // namespace rcbc_ros
