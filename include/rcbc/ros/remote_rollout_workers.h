#pragma once
// RemoteRolloutWorkers: trainer_node's side of remote collection (rcbc::rl::RemoteSlices over
// ROS). Worker k (rollout_worker_node, ~index k) is slot local_envs + k of every iteration.
//   - ~join_rollout (rcbc/JoinRollout): a worker offers itself; its env name and sizes must be the
//     trainer's. Accepted, it gets the layout of the policy, its slot and random seed, and is asked
//     for a slice from the next iteration on.
//   - ~policy (rcbc/PolicyBroadcast, latched): at the start of each iteration the parameters and
//     normaliser statistics, a new version number, and which joined worker collects which steps.
//   - ~rollout (rcbc/RolloutBatch): the slices, in batches tagged with the version. A batch of an
//     older version (or of the current one after its slice was given up on) is refused as stale,
//     one not asked for or not fitting as refused; both are counted.
// A worker whose slice is not complete worker_timeout seconds after the broadcast is dropped
// for the iteration (logged, counted; the trainer's own envs collect its slice) and must join
// again, which it does when the next broadcast leaves it out.
// Threads: request()/await() run in the training thread, the callbacks in the node's spinner;
// everything they share is under mutex_.
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include <ros/ros.h>

#include <rcbc/JoinRollout.h>
#include <rcbc/RolloutBatch.h>

#include "rcbc/envs/env.h"
#include "rcbc/rl/rollout_collector.h"
#include "rcbc/rl/trainer_config.h"
#include "rcbc/ros/rollout_messages.h"

namespace rcbc_ros {

struct RemoteWorkersOptions {
  int local_envs = 1;            // the trainer's own envs (slots 0 .. local_envs - 1)
  int remote_workers = 1;        // ~remote_workers
  double worker_timeout = 60.0;  // s after the broadcast
  std::uint64_t seed = 0;        // the run's seed
  double gamma = 0.99;
  int max_episode_steps = 0;
  std::string env;  // what a worker's env must be
  int observation_size = 0;
  int action_size = 0;
  std::size_t metrics = 0;  // the env's metric count
};

// The options of a trainer with `local_envs` envs (env 0: `env`) and `remote_workers` workers.
RemoteWorkersOptions remoteWorkersOptions(const rcbc::rl::TrainerConfig& config, const rcbc::envs::Env& env,
                                          int local_envs, int remote_workers, double worker_timeout);

// Counters for ~status, since the start.
struct RemoteWorkersCounts {
  int joined = 0;                 // workers that will be asked for the next slice
  long long joins = 0;            // accepted joins (first ones and rejoins)
  long long dropped = 0;          // slices given up on after worker_timeout (or a rejoin mid-iteration)
  long long stale_batches = 0;    // batches refused: older policy version or another trainer process
  long long refused_batches = 0;  // batches refused: not asked for, out of order, wrong sizes
  long long bytes_sent = 0;       // serialized PolicyBroadcast bytes (once per broadcast)
  long long bytes_received = 0;   // serialized RolloutBatch bytes accepted
};

class RemoteRolloutWorkers : public rcbc::rl::RemoteSlices {
 public:
  // Advertises ~join_rollout and ~policy and subscribes ~rollout on private_nh.
  RemoteRolloutWorkers(ros::NodeHandle private_nh, const RemoteWorkersOptions& options);

  // The policy layout a joining worker gets (call once the trainer has built its policy).
  void setPolicyLayout(const Policy& policy);

  // Before the first iteration: waits up to `seconds` until every worker has joined, so a run
  // starts with all its slots (and, on one machine, like the threaded run). Returns how many did.
  int waitForJoins(double seconds);

  int count() const override { return options_.remote_workers; }
  void request(const Policy& policy, double alpha, const std::vector<std::pair<int, int>>& bounds,
               bool record_observation_states) override;
  void await(std::vector<rcbc::rl::RolloutSlice>& slices, std::vector<bool>& arrived) override;

  RemoteWorkersCounts counts() const;

 private:
  struct Worker {
    bool joined = false;
    std::uint64_t first_version = 0;  // asked from this version on
    long long joins = 0;
    bool asked = false;  // for the current version
    SliceAssembly assembly;
  };
  bool joinCallback(rcbc::JoinRollout::Request& req, rcbc::JoinRollout::Response& res);
  void batchCallback(const rcbc::RolloutBatch::ConstPtr& msg);
  bool allArrived() const;  // under mutex_

  RemoteWorkersOptions options_;
  std::uint64_t session_;
  ros::ServiceServer join_srv_;
  ros::Publisher policy_pub_;
  ros::Subscriber rollout_sub_;

  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  std::vector<std::uint8_t> layout_;
  std::uint64_t version_ = 0;
  ros::WallTime deadline_;
  std::vector<Worker> workers_;
  RemoteWorkersCounts counts_;
};

}  // namespace rcbc_ros
