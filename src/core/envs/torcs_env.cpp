#include "rcbc/envs/torcs_env.h"

#include "rcbc/envs/torcs_reward.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace rcbc::envs {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTrackScale_m = 200.0;
constexpr double kSpeedScale_mps = 300.0 / 3.6;  // gym_torcs divides km/h by 300
constexpr double kWheelSpinScale_rad_s = 100.0;
constexpr double kRpmScale = 10000.0;

enum Metric {
  kSpeed,
  kSteering,
  kSteeringChange,
  kTrackPosition,
  kDistanceRaced,
  kLaps,
  kLastLapTime,
  kNumMetrics
};

}  // namespace

void torcsObservation(const torcs::ScrState& s, double* out) {
  out[0] = s.angle_rad / kPi;
  for (int i = 0; i < torcs::kScrTrackSensors; ++i) out[1 + i] = s.track_edges_m[i] / kTrackScale_m;
  out[20] = s.track_position;
  out[21] = s.speed_x_mps / kSpeedScale_mps;
  out[22] = s.speed_y_mps / kSpeedScale_mps;
  out[23] = s.speed_z_mps / kSpeedScale_mps;
  for (int i = 0; i < torcs::kScrWheels; ++i) out[24 + i] = s.wheel_spin_rad_s[i] / kWheelSpinScale_rad_s;
  out[28] = s.engine_rpm / kRpmScale;
}

TorcsEnv::TorcsEnv(TorcsEnvConfig config) : config_(std::move(config)) {
  if (config_.max_steps < 0 || config_.max_laps < 0 || config_.no_progress_grace_steps < 0)
    throw std::invalid_argument("TorcsEnv: max_steps, max_laps and no_progress_grace_steps must be >= 0");
  if (!(config_.step_timeout_s > 0.0) || !(config_.restart_timeout_s > 0.0))
    throw std::invalid_argument("TorcsEnv: step_timeout_s and restart_timeout_s must be > 0");
  torcs::TorcsSessionConfig session;
  session.client = config_.client;
  session.relaunch = config_.relaunch;
  if (config_.launch) {
    if (!(config_.learner_pause_s > 0))
      throw std::invalid_argument("TorcsEnv: learner_pause_s must be > 0 seconds");
    session.launch = *config_.launch;
    session.launch->client_timeout_s = config_.learner_pause_s;
    session.launch->client_gone_s = 0.0;
  }
  session_ = std::make_unique<torcs::TorcsSession>(std::move(session));
  if (config_.reset_by_relaunch && !session_->canRelaunch())
    throw std::invalid_argument(
        "TorcsEnv: reset_by_relaunch needs a relaunch callback or TorcsEnvConfig::launch");
  session_->start();
}

Space TorcsEnv::observationSpace() const {
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd lo = Eigen::VectorXd::Constant(kTorcsObservationSize, -inf);
  Eigen::VectorXd hi = Eigen::VectorXd::Constant(kTorcsObservationSize, inf);
  lo[0] = -1.0;
  hi[0] = 1.0;
  lo.segment(1, torcs::kScrTrackSensors).setConstant(-1.0 / kTrackScale_m);
  hi.segment(1, torcs::kScrTrackSensors).setConstant(1.0);
  lo[28] = 0.0;
  return Space::box(lo, hi);
}

Space TorcsEnv::actionSpace() const {
  return Space::box(Eigen::Vector3d(-1.0, 0.0, 0.0), Eigen::Vector3d(1.0, 1.0, 1.0));
}

std::vector<std::string> TorcsEnv::metricNames() const {
  return {"speed",          "steering",       "steering_change", "track_position",
          "distance_raced", "laps_completed", "last_lap_time"};
}

void TorcsEnv::relaunchServer(const std::string& why) {
  if (!session_->canRelaunch())
    throw std::runtime_error("TorcsEnv: " + why +
                             " and no relaunch callback is set (give TorcsEnvConfig::relaunch, " +
                             "e.g. from TorcsLauncher, or restart the server at " + session_->where() + ")");
  session_->relaunch();
  server_gone_ = false;
}

void TorcsEnv::startEpisode() {
  // Died between episodes (or during the last one): only a relaunch helps.
  if (ever_connected_ && !session_->serverRunning()) server_gone_ = true;
  if (!ever_connected_) {
    ever_connected_ = true;
  } else if (server_gone_) {
    relaunchServer("the server ended the race (***shutdown***)");
  } else if (config_.reset_by_relaunch) {
    relaunchServer("reset_by_relaunch");
  } else if (session_->client().connected() && !session_->requestRestart(config_.restart_timeout_s)) {
    relaunchServer("the server did not confirm a restart (meta 1) within " +
                   std::to_string(config_.restart_timeout_s) + " s");
  }
  // The handshake and the first state of the race: a stock server sends it once the handshake
  // is done. A TORCS that dies in the meantime, or stays silent (a relaunch on a loaded machine;
  // once, a relaunched TORCS answered no init string within the handshake timeout), is
  // relaunched: up to kFirstStateAttempts tries in all.
  constexpr int kFirstStateAttempts = 3;
  for (int attempt = 1;; ++attempt) {
    std::string failure;
    try {
      session_->connect();
    } catch (const torcs::ScrClientError& e) {
      if (!session_->canRelaunch()) throw;
      failure = e.what();
    }
    if (failure.empty()) {
      const auto event = session_->receive(state_, config_.step_timeout_s);
      if (event == torcs::TorcsSession::Event::State) return;
      failure = "expected the first state from " + session_->where() + " after the handshake, got " +
                torcs::toString(event);
    }
    if (attempt >= kFirstStateAttempts || !session_->canRelaunch()) {
      throw std::runtime_error("TorcsEnv: " + failure +
                               (attempt > 1 ? " (" + std::to_string(attempt) + " tries)" : ""));
    }
    ++server_failures_;
    std::fprintf(stderr, "TorcsEnv: %s; relaunching TORCS (server failures so far: %d)\n", failure.c_str(),
                 server_failures_);
    relaunchServer(failure);
  }
}

bool TorcsEnv::receiveAfterAction(torcs::TorcsSession::Event& event, std::string& failure) {
  event = session_->receive(state_, config_.step_timeout_s);
  if (event == torcs::TorcsSession::Event::Died) {
    failure = session_->lastDeath() + " during a step";
    return false;
  }
  if (event != torcs::TorcsSession::Event::Timeout) return true;
  failure = "no state from the SCR server at " + session_->where() + " within " +
            std::to_string(config_.step_timeout_s) + " s of an action (" +
            (session_->launcher() ? "torcs-bin runs but is stuck" : "TORCS stuck or gone?") + ")";
  return false;
}

void TorcsEnv::reset(Rng& /*rng*/, Step& step) {
  startEpisode();
  gearbox_.reset();
  steps_ = 0;
  laps_ = 0;
  last_lap_time_ = 0.0;
  steering_ = 0.0;
  steering_change_ = 0.0;
  step.reward = 0.0;
  step.terminated = step.truncated = step.diverged = false;
  step.discrete_state = -1;
  fill(step);
}

void TorcsEnv::fill(Step& step) const {
  step.observation.resize(kTorcsObservationSize);
  torcsObservation(state_, step.observation.data());
  step.metrics.resize(kNumMetrics);
  step.metrics[kSpeed] = state_.speed_x_mps;
  step.metrics[kSteering] = steering_;
  step.metrics[kSteeringChange] = steering_change_;
  step.metrics[kTrackPosition] = state_.track_position;
  step.metrics[kDistanceRaced] = state_.distance_raced_m;
  step.metrics[kLaps] = laps_;
  step.metrics[kLastLapTime] = last_lap_time_;
}

void TorcsEnv::step(const Eigen::VectorXd& action, Step& step) {
  if (action.size() != kTorcsActionSize)
    throw std::invalid_argument("TorcsEnv: action has " + std::to_string(action.size()) +
                                " values, expected 3 (steering, throttle, brake)");
  for (int i = 0; i < kTorcsActionSize; ++i)
    if (!std::isfinite(action[i]))
      throw std::invalid_argument("TorcsEnv: action[" + std::to_string(i) + "] (" +
                                  (i == 0   ? "steering"
                                   : i == 1 ? "throttle"
                                            : "brake") +
                                  ") is not finite");
  if (!session_->client().connected() || server_gone_)
    throw std::logic_error("TorcsEnv: step() before reset() or after the episode ended");

  const double steering = std::clamp(action[0], -1.0, 1.0);
  action_.steering = steering;
  action_.throttle = std::clamp(action[1], 0.0, 1.0);
  action_.brake = std::clamp(action[2], 0.0, 1.0);
  action_.clutch = 0.0;
  action_.gear = gearbox_.gearFor(state_, static_cast<std::uint64_t>(steps_) + 1);
  action_.meta = 0;
  steering_change_ = std::fabs(steering - steering_);
  steering_ = steering;

  const double prev_damage = state_.damage;
  const double prev_lap_time = state_.current_lap_time_s;
  session_->sendAction(action_);
  torcs::TorcsSession::Event event;
  std::string failure;
  const auto t0 = std::chrono::steady_clock::now();
  const bool answered = receiveAfterAction(event, failure);
  step.reward = 0.0;
  step.terminated = step.truncated = step.diverged = false;
  step.discrete_state = -1;
  if (!answered) {
    if (!session_->canRelaunch()) throw std::runtime_error("TorcsEnv: " + failure);
    // The episode ends here, observed from the last state; reset() relaunches the server.
    ++server_failures_;
    ++lost_steps_;
    server_gone_ = true;
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr,
                 "TorcsEnv: %s; noticed after %.2f s: the episode ends at step %d (truncated), the step in "
                 "flight is lost; the next reset relaunches TORCS (server failures so far: %d, lost steps: "
                 "%lld)\n",
                 failure.c_str(), waited, steps_, server_failures_, lost_steps_);
    step.truncated = true;
    fill(step);
    return;
  }
  if (event != torcs::TorcsSession::Event::State) {
    // The server ended (shutdown) or restarted the race by itself: the episode stops here,
    // observed from the last state we have.
    server_gone_ = event == torcs::TorcsSession::Event::Shutdown;
    step.truncated = true;
    fill(step);
    return;
  }
  ++steps_;
  // A lap completes when the lap clock starts again and a lap time was recorded.
  if (state_.current_lap_time_s + 1.0 < prev_lap_time && state_.last_lap_time_s > 0.0) {
    ++laps_;
    last_lap_time_ = state_.last_lap_time_s;
  }

  // One home for the reward and the end rules (torcs_reward.h): recorded drives are scored alike.
  step.reward = torcsReward(state_, prev_damage);
  step.terminated =
      torcsTermination(state_, steps_, config_.no_progress_grace_steps, config_.min_progress_mps).any();
  step.truncated = !step.terminated && ((config_.max_steps > 0 && steps_ >= config_.max_steps) ||
                                        (config_.max_laps > 0 && laps_ >= config_.max_laps));
  fill(step);
}

}  // namespace rcbc::envs
