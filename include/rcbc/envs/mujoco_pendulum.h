#pragma once
// The paper's section 4.2 environments: gymnasium's InvertedPendulum-v4 and
// InvertedDoublePendulum-v4 on MuJoCo 2.2, with the same model parameters, frame skip,
// observation, reward, termination, reset noise and stepping order (the table in
// docs/design.md, "MuJoCo pendulums", and config/mujoco/*.xml). The reward never mentions the cart
// target; the target only enters the metrics "cart_x" and "distance_to_target".
//
// Divergence: MuJoCo 2.2 silently resets mjData when qpos/qvel/qacc blow up (warnings
// BADQPOS/BADQVEL/BADQACC). Each env checks those counters after every mj_step, and the
// observation and reward for non-finite values (MuJoCo checks only at the start of a step), and
// ends the episode with Step::diverged = terminated = true (counted by divergenceCount()). A
// diverged step has reward 0 and the (finite) observation of the reset state, so no NaN or
// infinity reaches a learner.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "rcbc/envs/env.h"

struct mjModel_;
struct mjData_;

namespace rcbc::envs {

// A compiled MJCF model, shared read-only by every env built from it (each env has its own
// mjData, so envs sharing a model may run on different threads).
class MujocoModel {
 public:
  // Throws std::runtime_error naming the file and carrying MuJoCo's parser message when the
  // file is missing or invalid.
  static std::shared_ptr<const MujocoModel> load(const std::string& path);
  ~MujocoModel();
  MujocoModel(const MujocoModel&) = delete;
  MujocoModel& operator=(const MujocoModel&) = delete;

  const mjModel_* get() const { return model_; }
  const std::string& path() const { return path_; }

 private:
  MujocoModel(mjModel_* model, std::string path) : model_(model), path_(std::move(path)) {}
  mjModel_* model_;
  std::string path_;
};

// Path of a shipped model file: $RCBC_MODEL_DIR/<file> when that variable is set, else
// <source tree>/config/mujoco/<file>.
std::string mujocoModelPath(const std::string& file);

// MuJoCo warnings raised in this process. Their printing (stdout and MUJOCO_LOG.TXT) is muted
// once a model has been loaded through MujocoModel::load; they are counted here instead.
long mujocoWarningCount();

// Common part of both pendulums: cart on a slider driven by one motor.
// Action: 1 element, clipped to the actuator's ctrlrange (as MuJoCo's ctrllimited does).
// Episode: ends on the env's termination rule, on divergence, or is truncated after
// maxEpisodeSteps() steps (gymnasium's TimeLimit: 1000).
class MujocoPendulumEnv : public Env {
 public:
  ~MujocoPendulumEnv() override;
  MujocoPendulumEnv(const MujocoPendulumEnv&) = delete;
  MujocoPendulumEnv& operator=(const MujocoPendulumEnv&) = delete;

  Space observationSpace() const override;
  Space actionSpace() const override;
  std::vector<std::string> metricNames() const override { return {"cart_x", "distance_to_target"}; }
  void reset(Rng& rng, Step& step) override;
  // Throws std::invalid_argument (naming the env) for a non-finite action or one of the wrong
  // size, std::logic_error when no episode is running (call reset() first).
  void step(const Eigen::VectorXd& action, Step& step) override;
  std::string name() const override { return name_; }

  // Starts an episode at the given state without noise (gymnasium's set_state: qpos, qvel,
  // then mj_forward) and fills step like reset(). For tests and diagnostics. Finite values
  // only (std::invalid_argument otherwise); huge ones make MuJoCo diverge on the next step.
  void resetToState(const Eigen::VectorXd& qpos, const Eigen::VectorXd& qvel, Step& step);

  double targetX() const { return target_x_; }
  int frameSkip() const { return frame_skip_; }
  double dt() const;  // seconds per env step: timestep * frame skip
  int maxEpisodeSteps() const { return max_episode_steps_; }
  int elapsedSteps() const { return elapsed_; }
  long divergenceCount() const { return divergences_; }
  Eigen::VectorXd qpos() const;
  Eigen::VectorXd qvel() const;
  const MujocoModel& model() const { return *model_; }

 protected:
  MujocoPendulumEnv(std::string name, std::shared_ptr<const MujocoModel> model, int nq, int frame_skip,
                    double target_x, int max_episode_steps);

  virtual int observationSize() const = 0;
  virtual void writeObservation(Eigen::VectorXd& obs) const = 0;
  virtual void addResetNoise(Rng& rng) = 0;  // onto data_'s qpos and qvel (which hold qpos0, 0)
  virtual double reward() const = 0;         // after the frame_skip substeps
  virtual bool reachedTerminal(const Eigen::VectorXd& obs) const = 0;

  // Throws std::runtime_error naming the model file and what is wrong.
  [[noreturn]] void rejectModel(const std::string& what) const;
  int jointId(const char* joint_name, int joint_type) const;

  std::string name_;
  std::shared_ptr<const MujocoModel> model_;
  const mjModel_* m_;
  mjData_* d_ = nullptr;

 private:
  void resetData();  // back to qpos0, zero velocity, time, controls and warnings
  void finishReset(Step& step);
  void writeMetrics(Step& step) const;

  int frame_skip_;
  double target_x_;
  int max_episode_steps_;
  int elapsed_ = 0;
  bool running_ = false;
  long divergences_ = 0;
};

// InvertedPendulum-v4. Observation (4): qpos (cart x, pole angle), qvel. Reward +1 per step,
// including the terminating one. Terminated when |angle| > 0.2 or the observation is not
// finite. Reset: qpos0 and zero velocity plus U(-0.01, 0.01) on every qpos and qvel.
// Frame skip 2 at timestep 0.02 (dt 0.04 s).
class InvertedPendulumEnv final : public MujocoPendulumEnv {
 public:
  static constexpr double kDefaultTargetX = 0.5;

  explicit InvertedPendulumEnv(const std::string& model_path = mujocoModelPath("inverted_pendulum.xml"),
                               double target_x = kDefaultTargetX, int max_episode_steps = 1000);
  explicit InvertedPendulumEnv(std::shared_ptr<const MujocoModel> model, double target_x = kDefaultTargetX,
                               int max_episode_steps = 1000);

 protected:
  int observationSize() const override { return 4; }
  void writeObservation(Eigen::VectorXd& obs) const override;
  void addResetNoise(Rng& rng) override;
  double reward() const override { return 1.0; }
  bool reachedTerminal(const Eigen::VectorXd& obs) const override;
};

// InvertedDoublePendulum-v4. Observation (11): x, sin(q1), sin(q2), cos(q1), cos(q2),
// clip(qvel, +-10) (3), clip(qfrc_constraint, +-10) (3). Reward
// 10 - 0.01 x_tip^2 - (y_tip - 2)^2 - 1e-3 w1^2 - 5e-3 w2^2, the alive bonus 10 included on
// the terminating step too (v4); (x_tip, y_tip) is the "tip" site's position as mj_step
// leaves it (RK4: from its last stage evaluation, like gymnasium's data.site_xpos; the
// constraint forces likewise), w the unclipped hinge velocities. Terminated when y_tip <= 1 (or a non-finite
// observation). Reset: qpos0 + U(-0.1, 0.1), qvel 0.1 N(0, 1). Frame skip 5 at timestep 0.01 (dt 0.05 s).
class InvertedDoublePendulumEnv final : public MujocoPendulumEnv {
 public:
  static constexpr double kDefaultTargetX = 0.3;

  explicit InvertedDoublePendulumEnv(
      const std::string& model_path = mujocoModelPath("inverted_double_pendulum.xml"),
      double target_x = kDefaultTargetX, int max_episode_steps = 1000);
  explicit InvertedDoublePendulumEnv(std::shared_ptr<const MujocoModel> model,
                                     double target_x = kDefaultTargetX, int max_episode_steps = 1000);

  // Tip site position (x, height) as used by the last reward.
  Eigen::Vector2d tipPosition() const;

 protected:
  int observationSize() const override { return 11; }
  void writeObservation(Eigen::VectorXd& obs) const override;
  void addResetNoise(Rng& rng) override;
  double reward() const override;
  bool reachedTerminal(const Eigen::VectorXd& obs) const override;

 private:
  int tip_site_ = -1;
};

}  // namespace rcbc::envs
