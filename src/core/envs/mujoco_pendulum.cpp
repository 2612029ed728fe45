#include "rcbc/envs/mujoco_pendulum.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <random>
#include <stdexcept>

namespace rcbc::envs {
namespace {

std::atomic<long> g_warning_count{0};

// MuJoCo's default handler prints every first warning to stdout and appends it to
// MUJOCO_LOG.TXT in the working directory; during training that is noise, so count instead.
void countWarning(const char* /*message*/) { g_warning_count.fetch_add(1, std::memory_order_relaxed); }

void muteWarnings() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (mju_user_warning == nullptr) mju_user_warning = countWarning;
  });
}

// The warnings after which MuJoCo 2.2 has reset mjData (mj_checkPos/Vel/Acc).
constexpr int kResetWarnings[] = {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC};

}  // namespace

// ---------------------------------------------------------------------------------------------
std::shared_ptr<const MujocoModel> MujocoModel::load(const std::string& path) {
  muteWarnings();
  if (!std::ifstream(path).good()) {
    throw std::runtime_error("MuJoCo model file '" + path +
                             "' cannot be read (missing or no permission); pass the path of an MJCF file "
                             "such as config/mujoco/inverted_pendulum.xml or set RCBC_MODEL_DIR");
  }
  // The MJCF parser keeps global state in MuJoCo 2.2: one load at a time.
  static std::mutex load_mutex;
  char error[1000] = "";
  mjModel* model = nullptr;
  {
    std::lock_guard<std::mutex> lock(load_mutex);
    model = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  }
  if (model == nullptr) {
    throw std::runtime_error("MuJoCo model file '" + path + "' is invalid: " + error);
  }
  return std::shared_ptr<const MujocoModel>(new MujocoModel(model, path));
}

MujocoModel::~MujocoModel() { mj_deleteModel(model_); }

std::string mujocoModelPath(const std::string& file) {
  if (const char* dir = std::getenv("RCBC_MODEL_DIR"); dir != nullptr && *dir != '\0') {
    return (std::filesystem::path(dir) / file).string();
  }
  // This file is <root>/src/core/envs/mujoco_pendulum.cpp.
  const std::filesystem::path root =
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path().parent_path();
  return (root / "config" / "mujoco" / file).string();
}

long mujocoWarningCount() { return g_warning_count.load(std::memory_order_relaxed); }

// ---------------------------------------------------------------------------------------------
MujocoPendulumEnv::MujocoPendulumEnv(std::string name, std::shared_ptr<const MujocoModel> model, int nq,
                                     int frame_skip, double target_x, int max_episode_steps)
    : name_(std::move(name)),
      model_(std::move(model)),
      m_(nullptr),
      frame_skip_(frame_skip),
      target_x_(target_x),
      max_episode_steps_(max_episode_steps) {
  if (!model_) throw std::invalid_argument(name_ + ": null MuJoCo model");
  m_ = model_->get();
  if (!std::isfinite(target_x)) throw std::invalid_argument(name_ + ": target_x must be finite");
  if (max_episode_steps <= 0) {
    throw std::invalid_argument(name_ + ": max_episode_steps must be positive, got " +
                                std::to_string(max_episode_steps));
  }
  if (m_->nq != nq || m_->nv != nq || m_->nu != 1 || m_->na != 0) {
    rejectModel("expected nq = nv = " + std::to_string(nq) +
                ", one actuator and no activations, found nq = " + std::to_string(m_->nq) +
                ", nv = " + std::to_string(m_->nv) + ", nu = " + std::to_string(m_->nu) +
                ", na = " + std::to_string(m_->na));
  }
  if (m_->actuator_trntype[0] != mjTRN_JOINT) rejectModel("the actuator must drive a joint");
  if (m_->nmocap != 0) rejectModel("mocap bodies are not supported");
  d_ = mj_makeData(m_);
  if (d_ == nullptr) rejectModel("mj_makeData failed (out of memory?)");
}

MujocoPendulumEnv::~MujocoPendulumEnv() {
  if (d_ != nullptr) mj_deleteData(d_);
}

void MujocoPendulumEnv::rejectModel(const std::string& what) const {
  throw std::runtime_error(name_ + ": MuJoCo model '" + model_->path() + "' does not fit: " + what);
}

int MujocoPendulumEnv::jointId(const char* joint_name, int joint_type) const {
  const int id = mj_name2id(m_, mjOBJ_JOINT, joint_name);
  if (id < 0) rejectModel(std::string("no joint named '") + joint_name + "'");
  if (m_->jnt_type[id] != joint_type)
    rejectModel(std::string("joint '") + joint_name + "' has the wrong type");
  return id;
}

Space MujocoPendulumEnv::observationSpace() const {
  const int n = observationSize();
  const double inf = std::numeric_limits<double>::infinity();
  return Space::box(Eigen::VectorXd::Constant(n, -inf), Eigen::VectorXd::Constant(n, inf));
}

Space MujocoPendulumEnv::actionSpace() const {
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd lo(1), hi(1);
  lo[0] = m_->actuator_ctrllimited[0] ? m_->actuator_ctrlrange[0] : -inf;
  hi[0] = m_->actuator_ctrllimited[0] ? m_->actuator_ctrlrange[1] : inf;
  return Space::box(lo, hi);
}

double MujocoPendulumEnv::dt() const { return m_->opt.timestep * frame_skip_; }

Eigen::VectorXd MujocoPendulumEnv::qpos() const {
  return Eigen::Map<const Eigen::VectorXd>(d_->qpos, m_->nq);
}
Eigen::VectorXd MujocoPendulumEnv::qvel() const {
  return Eigen::Map<const Eigen::VectorXd>(d_->qvel, m_->nv);
}

void MujocoPendulumEnv::resetData() {
  // What mj_resetData leaves in the inputs mj_forward and mj_step read. mj_resetData itself
  // clears the whole arena (about 3 MB here): that memset cost more than a 6-step episode.
  // The test FreshAndReusedEnvsAgree checks that no history survives this.
  d_->time = 0;
  mju_copy(d_->qpos, m_->qpos0, m_->nq);
  mju_zero(d_->qvel, m_->nv);
  mju_zero(d_->qacc, m_->nv);
  mju_zero(d_->qacc_warmstart, m_->nv);
  mju_zero(d_->qfrc_applied, m_->nv);
  mju_zero(d_->xfrc_applied, 6 * m_->nbody);
  mju_zero(d_->ctrl, m_->nu);
  mju_zero(d_->userdata, m_->nuserdata);
  std::memset(d_->warning, 0, sizeof(d_->warning));
}

void MujocoPendulumEnv::reset(Rng& rng, Step& step) {
  resetData();
  addResetNoise(rng);
  finishReset(step);
}

void MujocoPendulumEnv::resetToState(const Eigen::VectorXd& qpos, const Eigen::VectorXd& qvel, Step& step) {
  if (qpos.size() != m_->nq || qvel.size() != m_->nv) {
    throw std::invalid_argument(name_ + ": resetToState needs qpos of size " + std::to_string(m_->nq) +
                                " and qvel of size " + std::to_string(m_->nv));
  }
  if (!qpos.allFinite() || !qvel.allFinite()) {
    throw std::invalid_argument(name_ + ": resetToState needs finite qpos and qvel");
  }
  resetData();
  Eigen::Map<Eigen::VectorXd>(d_->qpos, m_->nq) = qpos;
  Eigen::Map<Eigen::VectorXd>(d_->qvel, m_->nv) = qvel;
  finishReset(step);
}

void MujocoPendulumEnv::finishReset(Step& step) {
  mj_forward(m_, d_);  // derived quantities (site positions, constraint forces) of the new state
  elapsed_ = 0;
  running_ = true;
  step.observation.resize(observationSize());
  writeObservation(step.observation);
  step.reward = 0.0;
  step.terminated = step.truncated = step.diverged = false;
  step.discrete_state = -1;
  writeMetrics(step);
}

void MujocoPendulumEnv::writeMetrics(Step& step) const {
  step.metrics.resize(2);
  step.metrics[0] = d_->qpos[0];
  step.metrics[1] = std::abs(d_->qpos[0] - target_x_);
}

void MujocoPendulumEnv::step(const Eigen::VectorXd& action, Step& step) {
  if (action.size() != 1) {
    throw std::invalid_argument(name_ + ": action has " + std::to_string(action.size()) +
                                " elements, expected 1 (the cart force)");
  }
  if (!std::isfinite(action[0])) {
    throw std::invalid_argument(name_ + ": non-finite action " + std::to_string(action[0]));
  }
  if (!running_) {
    throw std::logic_error(name_ +
                           ": step() without a running episode; call reset() first (also after done)");
  }
  double ctrl = action[0];
  if (m_->actuator_ctrllimited[0]) {
    ctrl = std::clamp(ctrl, m_->actuator_ctrlrange[0], m_->actuator_ctrlrange[1]);
  }
  d_->ctrl[0] = ctrl;

  // gymnasium's do_simulation: ctrl, then frame_skip mj_steps; obs/reward/termination after.
  bool diverged = false;
  for (int k = 0; k < frame_skip_ && !diverged; ++k) {
    // mj_resetData clears the counters before MuJoCo increments them, so a count that was
    // already 1 would stay 1 after a second reset: zero them and look for any new warning.
    for (int w : kResetWarnings) d_->warning[w].number = 0;
    mj_step(m_, d_);
    for (int w : kResetWarnings) diverged = diverged || d_->warning[w].number > 0;
  }
  ++elapsed_;

  step.observation.resize(observationSize());
  writeObservation(step.observation);
  step.reward = reward();
  // MuJoCo checks qpos/qvel/qacc only at the start of each mj_step (and integrates on from its
  // own reset), so the last substep can still leave non-finite values: the same failure.
  diverged = diverged || !step.observation.allFinite() || !std::isfinite(step.reward);
  if (diverged) {
    // Nothing of a failed simulation reaches the learner: the episode ends with reward 0 (no
    // gain from breaking the simulator) at the finite reset state.
    resetData();
    mj_forward(m_, d_);
    writeObservation(step.observation);
    step.reward = 0.0;
  }
  step.diverged = diverged;
  step.terminated = diverged || reachedTerminal(step.observation);
  step.truncated = elapsed_ >= max_episode_steps_;
  step.discrete_state = -1;
  writeMetrics(step);
  if (diverged) ++divergences_;
  running_ = !step.done();
}

// ---------------------------------------------------------------------------------------------
InvertedPendulumEnv::InvertedPendulumEnv(const std::string& model_path, double target_x,
                                         int max_episode_steps)
    : InvertedPendulumEnv(MujocoModel::load(model_path), target_x, max_episode_steps) {}

InvertedPendulumEnv::InvertedPendulumEnv(std::shared_ptr<const MujocoModel> model, double target_x,
                                         int max_episode_steps)
    : MujocoPendulumEnv("InvertedPendulum-v4", std::move(model), 2, 2, target_x, max_episode_steps) {
  const int slider = jointId("slider", mjJNT_SLIDE);
  const int hinge = jointId("hinge", mjJNT_HINGE);
  if (m_->jnt_qposadr[slider] != 0 || m_->jnt_qposadr[hinge] != 1) {
    rejectModel("qpos must be (slider, hinge) in that order");
  }
}

void InvertedPendulumEnv::writeObservation(Eigen::VectorXd& obs) const {
  obs[0] = d_->qpos[0];
  obs[1] = d_->qpos[1];
  obs[2] = d_->qvel[0];
  obs[3] = d_->qvel[1];
}

void InvertedPendulumEnv::addResetNoise(Rng& rng) {
  std::uniform_real_distribution<double> noise(-0.01, 0.01);
  for (int i = 0; i < m_->nq; ++i) d_->qpos[i] += noise(rng);
  for (int i = 0; i < m_->nv; ++i) d_->qvel[i] += noise(rng);
}

bool InvertedPendulumEnv::reachedTerminal(const Eigen::VectorXd& obs) const { return std::abs(obs[1]) > 0.2; }

// ---------------------------------------------------------------------------------------------
InvertedDoublePendulumEnv::InvertedDoublePendulumEnv(const std::string& model_path, double target_x,
                                                     int max_episode_steps)
    : InvertedDoublePendulumEnv(MujocoModel::load(model_path), target_x, max_episode_steps) {}

InvertedDoublePendulumEnv::InvertedDoublePendulumEnv(std::shared_ptr<const MujocoModel> model,
                                                     double target_x, int max_episode_steps)
    : MujocoPendulumEnv("InvertedDoublePendulum-v4", std::move(model), 3, 5, target_x, max_episode_steps) {
  const int slider = jointId("slider", mjJNT_SLIDE);
  const int hinge = jointId("hinge", mjJNT_HINGE);
  const int hinge2 = jointId("hinge2", mjJNT_HINGE);
  if (m_->jnt_qposadr[slider] != 0 || m_->jnt_qposadr[hinge] != 1 || m_->jnt_qposadr[hinge2] != 2) {
    rejectModel("qpos must be (slider, hinge, hinge2) in that order");
  }
  tip_site_ = mj_name2id(m_, mjOBJ_SITE, "tip");
  if (tip_site_ < 0) rejectModel("no site named 'tip' (the free end of the second pole)");
}

void InvertedDoublePendulumEnv::writeObservation(Eigen::VectorXd& obs) const {
  obs[0] = d_->qpos[0];
  obs[1] = std::sin(d_->qpos[1]);
  obs[2] = std::sin(d_->qpos[2]);
  obs[3] = std::cos(d_->qpos[1]);
  obs[4] = std::cos(d_->qpos[2]);
  for (int i = 0; i < 3; ++i) obs[5 + i] = std::clamp(d_->qvel[i], -10.0, 10.0);
  for (int i = 0; i < 3; ++i) obs[8 + i] = std::clamp(d_->qfrc_constraint[i], -10.0, 10.0);
}

void InvertedDoublePendulumEnv::addResetNoise(Rng& rng) {
  std::uniform_real_distribution<double> uniform(-0.1, 0.1);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < m_->nq; ++i) d_->qpos[i] += uniform(rng);
  for (int i = 0; i < m_->nv; ++i) d_->qvel[i] += 0.1 * normal(rng);
}

Eigen::Vector2d InvertedDoublePendulumEnv::tipPosition() const {
  return {d_->site_xpos[3 * tip_site_], d_->site_xpos[3 * tip_site_ + 2]};
}

double InvertedDoublePendulumEnv::reward() const {
  const Eigen::Vector2d tip = tipPosition();
  const double dist_penalty = 0.01 * tip.x() * tip.x() + (tip.y() - 2.0) * (tip.y() - 2.0);
  const double w1 = d_->qvel[1], w2 = d_->qvel[2];
  const double vel_penalty = 1e-3 * w1 * w1 + 5e-3 * w2 * w2;
  return 10.0 - dist_penalty - vel_penalty;
}

bool InvertedDoublePendulumEnv::reachedTerminal(const Eigen::VectorXd& /*obs*/) const {
  return tipPosition().y() <= 1.0;
}

}  // namespace rcbc::envs
