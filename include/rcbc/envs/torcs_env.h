#pragma once
// TORCS through SCR as an rcbc::envs::Env (gym_torcs conventions, SI units).
//
// Observation (29 values, each scaled to be O(1); the same scales gym_torcs uses):
//   [0]      angle / pi                       car heading vs track axis, in [-1, 1]
//   [1..19]  track edges / 200 m              19 range finders, in [0, 1]; -0.005 (= -1 m) off track
//   [20]     trackPos                         0 on the axis, +1 left edge, -1 right edge (|.|>1 off track)
//   [21..23] speedX, speedY, speedZ / 83.33 m/s   (= km/h / 300, as gym_torcs)
//   [24..27] wheel spin velocity / 100 rad/s  FL FR RL RR
//   [28]     rpm / 10000                      SCR "rpm" (the stock server's engine rad/s x 10)
// torcsObservation() is the one implementation; demonstration code (vehicle/state from bags)
// must build observations with it too.
//
// Action (3 values): [steering in [-1, 1] (+1 full left, 1 = 0.366519 rad at the wheels),
//   throttle in [0, 1], brake in [0, 1]]. Values outside the box are clamped (a Gaussian
//   policy samples beyond it); a non-finite value throws std::invalid_argument. Separate
//   throttle and brake (not one combined axis) because demonstrations from the expert and
//   from people use both pedals independently (trail braking), and behaviour cloning must be
//   able to represent that.
// Gear: shifted inside the env by rcbc::torcs::Gearbox (torcs/gearbox.h), the bridge's gearbox
//   too: the SCR sample driver's shift points, at most one shift every 10 ticks; clutch 0
//   (TORCS's simulated clutch copes).
// Reward (m/s, per 20 ms control step): v*cos(angle) - |v*sin(angle)| - v*|trackPos| with
//   v = speedX in m/s (gym_torcs' DDPG variant, there in km/h); -1 instead whenever the
//   damage grew during the step (as gym_torcs does: it replaces, it does not add).
// Episode end:
//   terminated: off track (|trackPos| > 1), running backwards (cos(angle) < 0), or no
//     progress (v*cos(angle) < 5 km/h once more than no_progress_grace_steps have passed,
//     gym_torcs' 500-step rule);
//   truncated: max_laps completed laps, max_steps steps, or the server ended the race
//     (***shutdown***) or restarted it on its own.
// Reset: the first reset performs the handshake; later ones send `meta 1`, wait for
//   ***restart*** and identify again. When the server ended the race, did not confirm the
//   restart, or reset_by_relaunch is set, the relaunch callback (or the env's own
//   TorcsLauncher, see TorcsEnvConfig::launch) brings up a fresh server first. TORCS races are deterministic:
//   reset() does not use the RNG.
// Server failures: when the env's own TORCS (config.launch) dies during a step (checked every
//   0.1 s while waiting), or any server stays silent for step_timeout_s and a relaunch
//   callback exists, the episode ends there: that step returns truncated (reward 0, the last
//   observation; truncated rather than terminated because the MDP did not end: learners
//   bootstrap from the value), the failure is counted (serverFailures(), lostSteps()) and
//   logged on stderr, and the next reset() relaunches the server. Without a relaunch
//   callback a silent server still throws std::runtime_error.
// Metrics per step: speed (m/s, speedX), steering (applied, after clamping), steering_change
//   (|delta steering| vs the previous step; 0 on reset), track_position, distance_raced (m),
//   laps_completed (in this episode), last_lap_time (s of the latest completed lap; 0 before).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rcbc/envs/env.h"
#include "rcbc/torcs/gearbox.h"
#include "rcbc/torcs/scr_client.h"
#include "rcbc/torcs/torcs_launcher.h"
#include "rcbc/torcs/torcs_session.h"

namespace rcbc::envs {

inline constexpr int kTorcsObservationSize = 29;
inline constexpr int kTorcsActionSize = 3;

// Writes the 29-value normalised observation of `state` into out[0..29).
void torcsObservation(const torcs::ScrState& state, double* out);

struct TorcsEnvConfig {
  torcs::ScrClientConfig client;  // host, port, timeouts of the SCR link
  int max_steps = 20000;          // truncate after this many steps (0: no limit)
  int max_laps = 1;               // truncate after this many completed laps (0: no limit)
  int no_progress_grace_steps = 500;
  double min_progress_mps = 5.0 / 3.6;
  double step_timeout_s = 10.0;    // total wait for the state after an action, then throw
  double restart_timeout_s = 5.0;  // wait for ***restart*** after meta 1
  bool reset_by_relaunch = false;  // relaunch the server for every episode instead of meta 1
  // Brings a fresh server up on client.host:client.port (e.g. TorcsLauncher::relaunch).
  // Needed after ***shutdown***; without it such a reset throws std::runtime_error.
  std::function<void()> relaunch;
  // When set, the env runs its own TORCS (a TorcsLauncher with these options, started by
  // the constructor), drives car 0 on 127.0.0.1:launch->base_port (overriding client.host
  // and client.port) and relaunches it when needed (unless `relaunch` is given). Envs that
  // run side by side need distinct launch->base_port values.
  std::optional<torcs::TorcsLaunchOptions> launch;
  // The env's own TORCS waits this long for each action (it replaces launch->client_timeout_s,
  // and launch->client_gone_s by 0): a learner pauses between steps for its updates, and the
  // race must stay synchronous (reproducible) through them rather than run on in timed mode
  // after the stock client timeout of 1 s. TORCS still ends with this process.
  double learner_pause_s = 3600.0;
};

class TorcsEnv : public Env {
 public:
  explicit TorcsEnv(TorcsEnvConfig config);

  Space observationSpace() const override;
  Space actionSpace() const override;
  std::vector<std::string> metricNames() const override;
  void reset(Rng& rng, Step& step) override;
  void step(const Eigen::VectorXd& action, Step& step) override;
  std::string name() const override { return "torcs"; }

  // The latest state (SI units), e.g. for logging or a scripted driver.
  const torcs::ScrState& state() const { return state_; }
  const torcs::ScrClient& client() const { return session_->client(); }
  int stepsInEpisode() const { return steps_; }
  int relaunches() const { return session_->relaunches(); }
  // Episodes ended because the server died or went silent, and the steps lost with them (the
  // one in flight when it happened).
  int serverFailures() const { return server_failures_; }
  long long lostSteps() const { return lost_steps_; }
  // The env's own TORCS when config.launch was set, else null.
  torcs::TorcsLauncher* launcher() { return session_->launcher(); }

 private:
  void startEpisode();
  void relaunchServer(const std::string& why);
  void fill(Step& step) const;
  // Waits for the answer to an action; false when the server died or stayed silent.
  bool receiveAfterAction(torcs::TorcsSession::Event& event, std::string& failure);

  TorcsEnvConfig config_;
  std::unique_ptr<torcs::TorcsSession> session_;  // the SCR link, the own TORCS, relaunches
  torcs::ScrState state_;
  torcs::ScrAction action_;
  torcs::Gearbox gearbox_;
  bool ever_connected_ = false;
  bool server_gone_ = false;  // ***shutdown*** seen: only a relaunch helps
  int steps_ = 0;
  int laps_ = 0;
  int server_failures_ = 0;
  long long lost_steps_ = 0;
  double last_lap_time_ = 0.0;
  double steering_ = 0.0, steering_change_ = 0.0;
};

}  // namespace rcbc::envs
