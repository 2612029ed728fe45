#include "rcbc/ros/remote_rollout_workers.h"

#include <ros/serialization.h>

#include <algorithm>
#include <chrono>
#include <random>

#include <rcbc/PolicyBroadcast.h>

namespace rcbc_ros {

namespace {

template <typename M>
long long wireBytes(const M& msg) {
  return static_cast<long long>(ros::serialization::serializationLength(msg));
}

}  // namespace

RemoteWorkersOptions remoteWorkersOptions(const rcbc::rl::TrainerConfig& config, const rcbc::envs::Env& env,
                                          int local_envs, int remote_workers, double worker_timeout) {
  RemoteWorkersOptions o;
  o.local_envs = local_envs;
  o.remote_workers = remote_workers;
  o.worker_timeout = worker_timeout;
  o.seed = config.seed;
  o.gamma = config.ppo.gamma;
  o.max_episode_steps = config.ppo.max_episode_steps;
  o.env = env.name();
  o.observation_size = env.observationSpace().size;
  o.action_size = env.actionSpace().vectorSize();
  o.metrics = env.metricNames().size();
  return o;
}

RemoteRolloutWorkers::RemoteRolloutWorkers(ros::NodeHandle private_nh, const RemoteWorkersOptions& options)
    : options_(options), workers_(options.remote_workers) {
  // A new trainer process has a new session: workers of an earlier one join again.
  session_ = std::random_device{}() ^
             static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  policy_pub_ = private_nh.advertise<rcbc::PolicyBroadcast>("policy", 1, true);
  rollout_sub_ = private_nh.subscribe("rollout", 1000, &RemoteRolloutWorkers::batchCallback, this,
                                      ros::TransportHints().tcpNoDelay());
  join_srv_ = private_nh.advertiseService("join_rollout", &RemoteRolloutWorkers::joinCallback, this);
}

void RemoteRolloutWorkers::setPolicyLayout(const Policy& policy) {
  std::lock_guard<std::mutex> lock(mutex_);
  layout_ = policyLayout(policy);
}

bool RemoteRolloutWorkers::joinCallback(rcbc::JoinRollout::Request& req, rcbc::JoinRollout::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  res.accepted = false;
  if (req.worker < 0 || req.worker >= options_.remote_workers) {
    res.message = "worker index " + std::to_string(req.worker) + " is outside 0 .. " +
                  std::to_string(options_.remote_workers - 1) + " (the trainer's ~remote_workers is " +
                  std::to_string(options_.remote_workers) + ")";
  } else if (req.env != options_.env || req.observation_size != options_.observation_size ||
             req.action_size != options_.action_size) {
    res.message = "the worker's env '" + req.env + "' (" + std::to_string(req.observation_size) +
                  " observations, " + std::to_string(req.action_size) + " actions) is not the trainer's '" +
                  options_.env + "' (" + std::to_string(options_.observation_size) + ", " +
                  std::to_string(options_.action_size) +
                  "): give the worker the trainer's ~env and ~env_options";
  } else if (layout_.empty()) {
    res.message = "the trainer is still starting; try again";
  }
  if (!res.message.empty()) {
    ROS_WARN("trainer: rollout worker %d refused: %s", req.worker, res.message.c_str());
    return true;
  }
  Worker& w = workers_[req.worker];
  if (w.asked) {
    // A restarted worker cannot answer for its predecessor: give up on this iteration's slice now.
    w.asked = false;
    ++counts_.dropped;
    ROS_WARN(
        "trainer: rollout worker %d joined again during iteration version %llu: its slice is collected "
        "by the trainer's own envs",
        req.worker, static_cast<unsigned long long>(version_));
    arrived_.notify_all();
  }
  w.joined = true;
  w.first_version = version_ + 1;
  ++w.joins;
  ++counts_.joins;
  res.accepted = true;
  res.session = session_;
  res.first_version = w.first_version;
  // The first join takes the streams the threaded collector gives this slot; a rejoin new ones,
  // so a restarted worker does not repeat its predecessor's episodes.
  res.seed = w.joins == 1 ? options_.seed : rcbc::deriveSeed(options_.seed, 1000 + w.joins);
  res.slot = options_.local_envs + req.worker;
  res.num_slots = options_.local_envs + options_.remote_workers;
  res.gamma = options_.gamma;
  res.max_episode_steps = options_.max_episode_steps;
  res.policy_layout = layout_;
  ROS_INFO("trainer: rollout worker %d joined (slot %d of %d), used from the next iteration", req.worker,
           res.slot, res.num_slots);
  arrived_.notify_all();  // waitForJoins()
  return true;
}

void RemoteRolloutWorkers::request(const Policy& policy, double alpha,
                                   const std::vector<std::pair<int, int>>& bounds,
                                   bool record_observation_states) {
  rcbc::PolicyBroadcast msg;
  fillPolicyState(policy, msg);  // outside the lock: the callbacks need not wait for the copy
  msg.alpha = alpha;
  msg.record_observation_states = record_observation_states;
  msg.header.stamp = ros::Time::now();
  msg.session = session_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    msg.version = ++version_;
    for (int k = 0; k < count(); ++k) {
      Worker& w = workers_[k];
      w.asked = w.joined && w.first_version <= version_;
      if (!w.asked) continue;
      w.assembly = SliceAssembly(bounds[k].first, bounds[k].second, policy.inputSize(), policy.actionSize(),
                                 policy.observationSize(), options_.metrics);
      msg.workers.push_back(k);
      msg.slice_begin.push_back(bounds[k].first);
      msg.slice_end.push_back(bounds[k].second);
    }
    deadline_ = ros::WallTime::now() + ros::WallDuration(options_.worker_timeout);
    counts_.bytes_sent += wireBytes(msg);
  }
  policy_pub_.publish(msg);
}

void RemoteRolloutWorkers::batchCallback(const rcbc::RolloutBatch::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  Worker* w = msg->worker >= 0 && msg->worker < count() ? &workers_[msg->worker] : nullptr;
  // A worker collects only versions that asked it: an older version, or the current one after
  // its slice was given up on, is late work of a stalled worker (or of another trainer process).
  const bool stale = msg->session != session_ || msg->version < version_ ||
                     (w != nullptr && msg->version == version_ && !w->asked);
  if (stale) {
    ++counts_.stale_batches;
    ROS_WARN_THROTTLE(5.0,
                      "trainer: refused a rollout batch of worker %d collected with policy version %llu%s "
                      "(current %llu, given up on for it); %lld stale batches so far",
                      msg->worker, static_cast<unsigned long long>(msg->version),
                      msg->session != session_ ? " of another trainer process" : "",
                      static_cast<unsigned long long>(version_), counts_.stale_batches);
    return;
  }
  if (w == nullptr || msg->version != version_ || w->assembly.complete()) {
    ++counts_.refused_batches;
    ROS_WARN_THROTTLE(5.0, "trainer: refused a rollout batch of worker %d (version %llu): not asked for it",
                      msg->worker, static_cast<unsigned long long>(msg->version));
    return;
  }
  try {
    if (w->assembly.add(*msg)) arrived_.notify_all();
    counts_.bytes_received += wireBytes(*msg);
  } catch (const std::invalid_argument& e) {
    ++counts_.refused_batches;
    w->asked = false;  // collected locally; the worker is still joined
    ROS_ERROR(
        "trainer: rollout worker %d sent a batch that does not fit (%s): its slice is collected by the "
        "trainer's own envs",
        msg->worker, e.what());
    arrived_.notify_all();
  }
}

bool RemoteRolloutWorkers::allArrived() const {
  for (const Worker& w : workers_)
    if (w.asked && !w.assembly.complete()) return false;
  return true;
}

void RemoteRolloutWorkers::await(std::vector<rcbc::rl::RolloutSlice>& slices, std::vector<bool>& arrived) {
  std::unique_lock<std::mutex> lock(mutex_);
  // Short waits, so a shutdown is noticed.
  while (!allArrived() && ros::ok() && ros::WallTime::now() < deadline_)
    arrived_.wait_for(lock, std::chrono::milliseconds(100));
  for (int k = 0; k < count(); ++k) {
    Worker& w = workers_[k];
    if (!w.asked) continue;
    w.asked = false;
    if (w.assembly.complete()) {
      slices[k] = std::move(w.assembly.slice());
      arrived[k] = true;
      continue;
    }
    w.joined = false;
    ++counts_.dropped;
    ROS_WARN(
        "trainer: rollout worker %d sent no complete slice of policy version %llu within ~worker_timeout "
        "%.3g s: dropped, its steps collected by the trainer's own envs; it is used again once it joins "
        "again",
        k, static_cast<unsigned long long>(version_), options_.worker_timeout);
  }
}

int RemoteRolloutWorkers::waitForJoins(double seconds) {
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(seconds);
  std::unique_lock<std::mutex> lock(mutex_);
  const auto joined = [&] {
    return static_cast<int>(
        std::count_if(workers_.begin(), workers_.end(), [](const Worker& w) { return w.joined; }));
  };
  while (joined() < count() && ros::ok() && ros::WallTime::now() < until)
    arrived_.wait_for(lock, std::chrono::milliseconds(100));
  return joined();
}

RemoteWorkersCounts RemoteRolloutWorkers::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  RemoteWorkersCounts c = counts_;
  c.joined = 0;
  for (const Worker& w : workers_) c.joined += w.joined ? 1 : 0;
  return c;
}

}  // namespace rcbc_ros
