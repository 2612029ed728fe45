#pragma once
// TrainerNode: the ROS shell of rcbc::rl::Trainer (trainer_node). It reads demonstration bags,
// builds the env (rcbc::envs::makeEnv) and the trainer (options from the ~trainer namespace,
// through rcbc::rl::setTrainerOption), then trains in run():
//   - after every iteration: ~status (rcbc/TrainingStatus, latched), a CSV row, a console line
//     (iteration, steps, return, lambda, constraint, alpha, time left);
//   - every ~checkpoint_every iterations, at the end and on SIGINT/SIGTERM: a checkpoint
//     (written atomically by Checkpoint::save), its path announced on ~checkpoint (std_msgs/String,
//     latched);
//   - ~set_alpha (rcbc/SetAlpha): a finite alpha within [~alpha_min, ~alpha_max] is applied from
//     the next iteration (Trainer::setAlpha) and mirrored to ~alpha; anything else is refused
//     and changes nothing.
//   - ~remote_workers > 0: rollout_worker_node processes collect the slots after the local envs
//     (RemoteRolloutWorkers: ~join_rollout, ~policy, ~rollout; see docs/design.md).
// Threads: training runs in the thread that calls run(); an AsyncSpinner (one thread, started
// by run()) serves ~set_alpha at once, so a caller never waits for an iteration to end. The
// service only records the request under mutex_; run() applies it between iterations, the
// only time the trainer is not in use.
#include <atomic>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <ros/ros.h>

#include <rcbc/SetAlpha.h>

#include "rcbc/data/demonstration_dataset.h"
#include "rcbc/envs/env.h"
#include "rcbc/rl/checkpoint_selection.h"
#include "rcbc/rl/trainer.h"
#include "rcbc/ros/remote_rollout_workers.h"

namespace rcbc_ros {

// Every parameter of the node, read once at start (readTrainerNodeParameters).
struct TrainerNodeParameters {
  std::string package_dir;        // ~package_dir: relative paths are taken from here
  std::string env = "gridworld";  // ~env: gridworld, inverted_pendulum, inverted_double_pendulum
  std::map<std::string, std::string> env_options;      // ~env_options/<key>: makeEnv options
  std::string algorithm;                               // ~algorithm: ppo, ppo_rs, ppo_gail, rcbc, constrain2
  std::map<std::string, std::string> trainer_options;  // ~trainer/...: flattened to dotted keys
  std::vector<std::string> demonstrations;         // ~demonstrations: bag paths or globs (list or one string)
  std::string transition_topic = "demonstration";  // ~transition_topic: Transition bags (non-vehicle envs)
  std::string state_topic = "vehicle/state";       // ~state_topic: vehicle bags
  std::string command_topic = "vehicle/command";   // ~command_topic: vehicle bags
  double pairing_tolerance = 0.02;                 // ~pairing_tolerance (s): latest answer to a state
  std::string pairing_clock = "header";            // ~pairing_clock: header (stamps) or receive (bag time)
  int iterations = 100;               // ~iterations: to run (after a resumed run's own); 0 = until Ctrl-C
  int checkpoint_every = 10;          // ~checkpoint_every: iterations between checkpoints (0: end only)
  std::string checkpoint_dir;         // ~checkpoint_dir: where checkpoints go
  std::string run_name;               // ~run_name: file name stem (default <algorithm>_<env>)
  std::string log_dir;                // ~log_dir: CSV log directory ("" = no CSV)
  double alpha_min = 0.0;             // ~alpha_min
  double alpha_max = 1.0;             // ~alpha_max
  std::string init_checkpoint;        // ~init_checkpoint: start from this model
  std::string init_mode = "correct";  // ~init_mode: correct (Eq. 7, rcbc) | resume | start
  int num_workers = 1;                // ~num_workers: envs collecting in parallel (torcs: ports base + i)
  int eval_every = 0;                 // ~eval_every: iterations between deterministic evaluations (0: none)
  int eval_episodes = 1;              // ~eval_episodes: per evaluated alpha
  std::vector<double> eval_alphas;    // ~eval_alphas: empty: alpha_samples (conditioned) or the run's alpha
  int remote_workers = 0;             // ~remote_workers: rollout_worker_node slots after the local envs
  double worker_timeout = 60.0;  // ~worker_timeout (s): a remote slice not complete by then is collected here
};

// Reads the private parameters of `nh` (a "~" NodeHandle). Throws std::invalid_argument naming
// the parameter when one is missing, of the wrong type or out of range, and for ~trainer keys
// that setTrainerOption rejects.
TrainerNodeParameters readTrainerNodeParameters(const ros::NodeHandle& nh);

// ~env_options of `nh` as makeEnv options (nested maps flattened to dotted keys, lists joined
// with commas); empty when not set. std::invalid_argument when it is not a map.
std::map<std::string, std::string> readEnvOptions(const ros::NodeHandle& nh);

// ~demonstrations entries expanded: globs matched (sorted), relative paths taken from
// package_dir. A glob that matches nothing, or a plain path that does not exist, is kept as
// given so the bag reader reports it by name.
std::vector<std::string> expandDemonstrationPaths(const std::vector<std::string>& entries,
                                                  const std::string& package_dir);

// The progress line's return. Long episodes span iterations (TORCS: 4000 steps, iterations of
// 2048), so an iteration in which none ended shows the last mean return with its age rather
// than "nan": "return 85.3", "return 85.3 (2 it ago)", "return - (no episode ended yet)".
class LastEpisodeReturn {
 public:
  void update(int iteration, int episodes, double mean_return);
  std::string text(int iteration) const;

 private:
  double mean_return_ = 0.0;
  int iteration_ = 0;  // 0: no episode has ended yet
};

class TrainerNode {
 public:
  // Reads and checks the parameters, loads the demonstrations, builds env and trainer,
  // advertises ~status, ~checkpoint and ~set_alpha. Throws std::exception with a message
  // naming the parameter or file on any problem.
  TrainerNode(ros::NodeHandle nh, ros::NodeHandle private_nh);
  ~TrainerNode();

  // Trains until ~iterations are done, a stop was requested or ROS shuts down; saves the final
  // checkpoint (a save that fails on the way is reported and retried at the next; the final one
  // failing throws std::runtime_error with the reason). Returns the number of iterations run.
  int run();

  // Async-signal-safe: the loop finishes its iteration, saves and returns.
  static void requestStop();
  // SIGINT and SIGTERM -> requestStop() (use with ros::init_options::NoSigintHandler).
  static void installSignalHandlers();

  const TrainerNodeParameters& parameters() const { return params_; }

 private:
  bool setAlphaCallback(rcbc::SetAlpha::Request& req, rcbc::SetAlpha::Response& res);
  void loadDemonstrations();
  void applyPendingAlpha();
  void publishStatus(const rcbc::rl::IterationStats& stats);
  void writeCsv(const rcbc::rl::IterationStats& stats);
  void logProgress(const rcbc::rl::IterationStats& stats, double seconds_per_iteration);
  // Returns the path written and announced; "" when the save failed (checkpoint_error_ says why,
  // the previous checkpoint is kept and training goes on).
  std::string saveCheckpoint();
  void reportTorcsDeaths(int iteration);  // TORCS deaths the envs survived, on /rosout
  // Deterministic evaluation; a new best (checkpoint_selection.h) is saved as <run>_best.ckpt.
  void evaluateAndKeepBest();

  ros::NodeHandle nh_, private_nh_;
  TrainerNodeParameters params_;
  rcbc::rl::TrainerConfig config_;
  std::unique_ptr<rcbc::envs::Env> env_;                      // env 0 (the training env)
  std::vector<std::unique_ptr<rcbc::envs::Env>> extra_envs_;  // envs 1 .. ~num_workers - 1
  rcbc::data::DemonstrationDataset demonstrations_;
  bool has_demonstrations_ = false;
  std::unique_ptr<RemoteRolloutWorkers> remote_workers_;  // ~remote_workers > 0
  std::unique_ptr<rcbc::rl::Trainer> trainer_;
  ros::Publisher status_pub_, checkpoint_pub_;
  ros::ServiceServer set_alpha_srv_;
  std::ofstream csv_;
  std::string csv_path_;
  int last_saved_iteration_ = -1;
  std::string last_good_checkpoint_;
  std::string checkpoint_error_;  // why the last save failed; "" when it worked
  LastEpisodeReturn last_return_;
  int torcs_failures_reported_ = 0;
  int last_iteration_ = 0;  // iteration at which run() stops (0: none)
  std::ofstream eval_csv_;  // <run>_eval.csv
  rcbc::rl::BestCheckpointRule best_;
  int last_evaluated_iteration_ = -1;

  std::mutex mutex_;            // guards the fields below (service thread <-> training thread)
  double alpha_ = 0.0;          // alpha in force or requested (what ~set_alpha reports as previous)
  bool alpha_pending_ = false;  // alpha_ differs from the trainer's, apply before the next iteration

  static std::atomic<bool> stop_requested_;
};

}  // namespace rcbc_ros
