#pragma once
// PolicyNode: drives a car with a trained checkpoint (policy_node). For every vehicle/state it
// publishes exactly one vehicle/command, carrying the state's header (the bridge's synchronous
// mode waits for the command stamped like its state):
//   observation = rcbc::envs::torcsObservation(fromMsg(state))   (TorcsEnv's layout)
//   [steering, throttle, brake] = the policy's deterministic action (or a sample,
//   ~deterministic false), gear 0 (the bridge shifts with TorcsEnv's gearbox), clutch 0.
// A state that cannot be turned into an observation (wrong sensor counts, non-finite values)
// is answered with a brake command (throttle 0, brake 1, wheel centred) and counted.
//
// Checkpoints: at start the ~policy (and every ~policy_library entry) must hold a policy over
// TorcsEnv's 29-value observation and 3-value box action; anything else is an error naming
// the file, its spec and the spec the topics carry. Hot reload: a path announced on
// ~checkpoint_topic (trainer_node's ~checkpoint) becomes the policy in use; ~reload
// (std_srvs/Trigger) reads the file in use again. A checkpoint that fails to load or check
// leaves the previous policy driving.
// ~set_alpha (rcbc/SetAlpha): an alpha-conditioned policy takes the new alpha at the next
// state; with ~policy_library the checkpoint trained for the nearest alpha is switched in and
// the reply says which; a single fixed-alpha policy refuses any other alpha, naming its own.
// Callbacks run one at a time (ros::spin), so no locking is needed.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>

#include <rcbc/SetAlpha.h>
#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

#include "rcbc/common/random.h"
#include "rcbc/rl/actor_critic.h"

namespace rcbc_ros {

struct PolicyNodeParameters {
  std::string package_dir;                    // ~package_dir: relative checkpoint paths are taken from here
  std::string policy;                         // ~policy: checkpoint to drive with
  std::vector<std::string> policy_library;    // ~policy_library: fixed-alpha checkpoints for ~set_alpha
  std::string state_topic = "vehicle/state";  // ~state_topic
  std::string command_topic = "vehicle/command";  // ~command_topic
  std::string checkpoint_topic;  // ~checkpoint_topic: new-checkpoint announcements ("" = none)
  bool deterministic = true;     // ~deterministic: mean action (false: sample)
  double alpha = -1.0;           // ~alpha: initial alpha (< 0: the checkpoint's)
  int seed = 1;                  // ~seed: sampling RNG (~deterministic false)
  double status_period = 1.0;    // ~status_period (s, wall)
};

PolicyNodeParameters readPolicyNodeParameters(const ros::NodeHandle& nh);

// A loaded checkpoint's policy and what it was trained for.
struct LoadedPolicy {
  std::string path;
  rcbc::rl::Policy policy;
  double trained_alpha = 0.0;         // metadata "alpha"
  std::vector<double> alpha_samples;  // metadata "alpha_samples" (alpha-conditioned training)
  bool alpha_conditioned() const { return policy.config().alpha_conditioned; }
};

// Loads `path` and checks that its policy reads TorcsEnv observations and writes TorcsEnv
// actions. Throws std::runtime_error naming the file, its spec and the expected one.
LoadedPolicy loadVehiclePolicy(const std::string& path);

class PolicyNode {
 public:
  // Reads the parameters and loads and checks every checkpoint (throws std::exception naming
  // the parameter or the file), then subscribes and advertises.
  PolicyNode(ros::NodeHandle nh, ros::NodeHandle private_nh);

  const LoadedPolicy& active() const { return *active_; }
  double alpha() const { return alpha_; }

 private:
  void stateCallback(const rcbc::VehicleState::ConstPtr& msg);
  void checkpointCallback(const std_msgs::String::ConstPtr& msg);
  bool reloadCallback(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool setAlphaCallback(rcbc::SetAlpha::Request& req, rcbc::SetAlpha::Response& res);
  // Loads and checks `path`; on success it becomes the active policy (keeping the alpha in
  // use when the new one is alpha-conditioned). Returns false with `error` set otherwise.
  bool switchTo(const std::string& path, std::string& error);
  void activate(std::shared_ptr<LoadedPolicy> policy);
  void publishStatus();

  ros::NodeHandle nh_, private_nh_;
  PolicyNodeParameters params_;
  std::shared_ptr<LoadedPolicy> active_;
  std::vector<std::shared_ptr<LoadedPolicy>> library_;
  double alpha_ = 0.0;
  rcbc::Rng rng_;
  ros::Subscriber state_sub_, checkpoint_sub_;
  ros::Publisher command_pub_, status_pub_;
  ros::ServiceServer reload_srv_, set_alpha_srv_;
  ros::WallTimer status_timer_;
  Eigen::VectorXd observation_;
  std::uint64_t commands_ = 0, rejected_states_ = 0;
  double inference_sum_us_ = 0.0, inference_max_us_ = 0.0;
  std::uint64_t inference_count_ = 0;
};

}  // namespace rcbc_ros
