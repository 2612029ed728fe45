#pragma once
// TorcsBridge: the ROS node that owns the link to TORCS (torcs_bridge_node).
//
// It starts TORCS through rcbc::torcs::TorcsLauncher (or connects to any SCR server), runs
// the SCR loop, and for every state it
//   1. publishes /clock (simulated time = tick x 20 ms), vehicle/state (SI units) and the
//      odom -> base_link transform (when the server sends a pose);
//   2. in synchronous mode, waits up to ~sync_command_wait (wall time) for the command that
//      answers this state: a vehicle/command received after the state was published whose
//      header.stamp is not older than the state's stamp (drivers copy the state's stamp);
//   3. sends one action: the latest command, unless the watchdog holds the car.
// Watchdog: the car is braked (~timeout_brake) with the wheel centred when no command was
// ever received, when the latest one was non-finite, or when it is older than
// ~command_timeout. Command age is measured in simulated time (receipt tick to current
// tick), so the timeout means the same whatever the real-time factor. Non-finite commands
// are rejected and counted; out-of-range ones are clamped and counted. Commands from two
// publishers (two callerids heard within ~command_timeout of simulated time or 0.5 s of wall
// time, whichever is longer) are a conflict: the car brakes and /diagnostics names both,
// until only one publisher is left.
// Faults around the bridge:
//   - TORCS (launched here) dies: noticed within ~0.1 s, ERROR on /diagnostics naming how it
//     ended, commands received while it is gone are dropped, TORCS is relaunched and the new
//     race starts braked until a fresh command; the lost ticks and wall time are logged.
//   - roscore goes away (MasterWatch): the car is braked to a standstill, then run() returns
//     and masterLost() is true (the node exits with MasterWatch::kExitCode).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

#include "rcbc/torcs/command_arbiter.h"
#include "rcbc/torcs/gearbox.h"
#include "rcbc/torcs/scr_client.h"
#include "rcbc/torcs/torcs_session.h"

namespace rcbc_ros {

class MasterWatch;

// Every parameter of the node, read once at start (see readTorcsBridgeParameters).
struct TorcsBridgeParameters {
  // TORCS process
  bool launch_torcs = true;             // ~launch_torcs: start TORCS here, else connect to host:port
  std::string track = "g-track-1";      // ~track: TORCS track name (a dir under tracks/<category>/)
  std::string track_category = "road";  // ~track_category: road, oval or dirt
  int laps = 3;                         // ~laps: race length; the server says ***shutdown*** after it
  bool headless = true;                 // ~headless: console mode (no display, faster than real time)
  // SCR link
  std::string host = "127.0.0.1";   // ~host (ignored when launching: always localhost)
  int port = 3001;                  // ~port: SCR port (3001 + robot index); 0 when launching: any free port
  bool synchronous = true;          // ~synchronous: the server waits for every action
  double handshake_timeout = 10.0;  // ~handshake_timeout (s, wall)
  double receive_timeout = 1.0;     // ~receive_timeout (s, wall): no state this long = link lost
  // Pacing (synchronous mode)
  double sync_command_wait = 0.02;  // ~sync_command_wait (s, wall): wait for the answer
  // ~answer_spin (s, wall): poll for the answer this long before blocking. Pays off only when
  // the policy shares the process (nodelets: an answer in ~30 us, a blocked thread's wake-up
  // ~25 us); across processes it would only take a core from the policy. 0 = block at once.
  double answer_spin = 0.0;
  double real_time_factor = 0.0;  // ~real_time_factor: cap of sim/wall speed, 0 = none
  // Commands and watchdog
  double command_timeout = 0.2;  // ~command_timeout (s, simulated)
  double timeout_brake = 1.0;    // ~timeout_brake: brake applied by the watchdog (0..1)
  bool automatic_gear = true;    // ~automatic_gear: gear 0 in a command = the bridge shifts
  // Outputs
  bool publish_clock = true;             // ~publish_clock
  bool publish_tf = true;                // ~publish_tf
  std::string odom_frame = "odom";       // ~odom_frame
  std::string base_frame = "base_link";  // ~base_frame
  double diagnostic_period = 1.0;        // ~diagnostic_period (s, wall)
  // Race end
  bool exit_at_race_end = false;  // ~exit_at_race_end: shut the node down at ***shutdown***
  // Start
  int wait_for_subscribers = 0;           // ~wait_for_subscribers: hold the race start until
                                          // vehicle/state has this many subscribers
  double subscriber_wait_timeout = 30.0;  // ~subscriber_wait_timeout (s, wall): then start anyway
};

// Reads the private parameters of `nh` (a "~" NodeHandle). Throws std::invalid_argument
// naming the parameter, its value and the accepted range when one is out of range or has
// the wrong type.
TorcsBridgeParameters readTorcsBridgeParameters(const ros::NodeHandle& nh);

class TorcsBridge {
 public:
  // Reads and checks the parameters (throws std::invalid_argument), advertises topics and
  // the ~restart service. Does not contact TORCS yet: run() does.
  TorcsBridge(ros::NodeHandle nh, ros::NodeHandle private_nh);
  ~TorcsBridge();
  TorcsBridge(const TorcsBridge&) = delete;
  TorcsBridge& operator=(const TorcsBridge&) = delete;

  // Starts TORCS when asked, then runs the SCR loop until ros::ok() turns false (or the race
  // ends with ~exit_at_race_end). Callbacks must be served by another thread meanwhile
  // (torcs_bridge_node runs an AsyncSpinner): this thread is the SCR loop.
  void run();

  const TorcsBridgeParameters& parameters() const { return params_; }
  // True when run() returned because roscore went away.
  bool masterLost() const;
  // Makes run() return soon (from any thread; the nodelet's unload). TORCS is stopped by the
  // destructor.
  void requestStop() { stop_ = true; }

 private:
  struct Counters {
    std::uint64_t states = 0;                // states published
    std::uint64_t answered_in_time = 0;      // sync: the answer arrived within the wait
    std::uint64_t answer_waits_expired = 0;  // sync: stepped without the answer
    std::uint64_t reconnects = 0;
    std::uint64_t relaunches = 0;
    std::uint64_t restarts = 0;
    std::uint64_t receive_timeouts = 0;    // ~receive_timeout without a state
    std::uint64_t torcs_deaths = 0;        // torcs-bin ended while the race ran
    std::uint64_t dropped_while_down = 0;  // commands received while TORCS was gone
  };

  void commandCallback(const ros::MessageEvent<rcbc::VehicleCommand const>& event);
  bool restartCallback(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);

  // Brings the link up (launching or relaunching TORCS when this node owns it). Returns
  // false when ros::ok() turned false first.
  bool establishLink(bool relaunch);
  // Publishes clock, state and tf for `state`; returns its simulated time.
  ros::Time publishState(const rcbc::torcs::ScrState& state);
  // Waits (bounded) for the command answering the state stamped `stamp`.
  void waitForAnswer(const ros::Time& stamp);
  // The action for the current tick, from the latest command or the watchdog.
  rcbc::torcs::ScrAction chooseAction(const rcbc::torcs::ScrState& state, const ros::Time& now);
  void paceRealTime(const ros::Time& sim_now);
  void performRestart();
  // torcs-bin ended on its own: report, drop commands, relaunch. False when ros::ok() ended first.
  bool recoverFromTorcsDeath(std::uint64_t race_ticks);
  // Logs the outage once the relaunched TORCS sends its first state.
  void reportRecovery();
  void diagnoseLink(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void diagnoseRate(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void diagnoseCommands(diagnostic_updater::DiagnosticStatusWrapper& stat);

  ros::NodeHandle nh_, private_nh_;
  TorcsBridgeParameters params_;
  ros::Publisher state_pub_, clock_pub_, applied_pub_;
  ros::Subscriber command_sub_;
  ros::ServiceServer restart_srv_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  diagnostic_updater::Updater updater_;

  // The SCR link, the TORCS launched here (if any) and its relaunches; launcher_ (null when
  // not launching) and client_ point into it.
  std::unique_ptr<rcbc::torcs::TorcsSession> session_;
  rcbc::torcs::TorcsLauncher* launcher_ = nullptr;
  rcbc::torcs::ScrClient* client_ = nullptr;
  std::unique_ptr<MasterWatch> master_watch_;
  std::atomic<bool> stop_{false};

  // Simulated time: tick x 20 ms plus an offset that keeps /clock monotonic across restarts
  // (ticks start from 0 again in a new race).
  double sim_offset_s_ = 0.0;
  double last_sim_s_ = -1.0;
  bool last_sim_session_start_pending_ = true;  // the next state starts a new session
  std::uint64_t own_tick_ = 0;                  // tick count for servers that send no (tick N)
  rcbc::torcs::Gearbox gearbox_;                // for commands with gear 0 (TorcsEnv's gearbox)
  std::string link_state_ = "not connected";
  // TORCS deaths (run thread only).
  bool torcs_down_ = false;        // from the death until the relaunched TORCS's first state
  std::string last_torcs_death_;   // what happened, for /diagnostics and the log
  std::uint64_t lost_ticks_ = 0;   // ticks of the race in progress at the last death
  double outage_wall_s_ = 0.0;     // wall time without states at the last death
  ros::WallTime last_state_wall_;  // when the last state arrived
  ros::WallTime outage_start_;     // the last state before the death
  ros::WallTime pace_wall_start_;
  double pace_sim_start_ = -1.0;

  // Shared with the callback threads (mutex_).
  std::mutex mutex_;
  std::condition_variable answer_cv_;
  // Watchdog, two publishers, NaN and range: which action reaches the car.
  rcbc::torcs::CommandArbiter arbiter_;
  bool dropping_commands_ = false;  // TORCS is gone: commands are dropped
  bool report_now_ = false;         // publish /diagnostics now (a conflict began or ended)
  double published_sim_s_ = -1.0;   // sim time of the last published state
  ros::Time awaited_stamp_;         // stamp of the state waiting for its answer
  bool awaiting_answer_ = false;
  bool answered_ = false;
  Counters counters_;
  // ~restart handshake between the service thread and the loop.
  bool restart_requested_ = false;
  bool restart_done_ = false;
  bool restart_ok_ = false;
  std::string restart_message_;
  std::condition_variable restart_cv_;

  // Rates for diagnostics: counts at the previous report.
  std::uint64_t rate_states_prev_ = 0;
  double rate_sim_prev_ = -1.0;
  ros::WallTime rate_wall_prev_;
};

}  // namespace rcbc_ros
