#pragma once
// Vehicle demonstrations: a bag of vehicle/state and vehicle/command (record_demo.launch)
// becomes (observation, action) pairs in TorcsEnv's layout, so RCBC's behaviour-cloning term
// sees exactly what the trainer's TORCS env produces:
//   observation = rcbc::envs::torcsObservation(fromMsg(state))          (29 values)
//   action      = [steering, throttle, brake] of the answering command, after the bridge's
//                 own check (checkCommand: clamped into range as the car received it)
//
// Pairing ("the command that answered the state"): every message is timed by its
// header.stamp (the bridge stamps states with simulated time; drivers copy the state's stamp
// into their answer), or by its bag time when the stamp is zero. A command answers state i
// when its time t_c satisfies  t_i <= t_c <= t_i + tolerance  and  t_c < t_{i+1}  (states
// sorted by time). The first such command (bag order) is the answer; later ones in the same
// window are counted as extra answers and ignored. tolerance defaults to 0.02 s, one TORCS
// control tick: an answer later than that was not what the car did for this state.
// Skipped states (and why) and unpaired commands are counted in the report.
//
// Episodes: a pair ends an episode (done) when it is the last one, when the next kept pair is
// more than `episode_gap` seconds later, or when distance_raced goes backwards (a restart).
// Rewards are stored as 0: behaviour cloning uses observations and actions only.
#include <map>
#include <string>
#include <vector>

#include "rcbc/data/demonstration_dataset.h"

namespace rcbc_ros {

constexpr const char* kDefaultStateTopic = "vehicle/state";
constexpr const char* kDefaultCommandTopic = "vehicle/command";

// How a message is timed for pairing: its header.stamp (the exact answer, the default), or the
// time the bag received it (for a bag whose state and command stamps are on different clocks).
enum class PairingClock { Header, Receive };

struct VehiclePairingOptions {
  std::string state_topic = kDefaultStateTopic;      // "vehicle/state" also matches "/vehicle/state"
  std::string command_topic = kDefaultCommandTopic;  // likewise
  double tolerance = 0.02;                           // s: latest answer after its state
  double episode_gap = 1.0;                          // s between kept pairs that splits episodes
  PairingClock clock = PairingClock::Header;
};

// What reading a vehicle bag kept and skipped.
struct VehicleBagReport {
  int states = 0;             // VehicleState messages on the state topic
  int commands = 0;           // VehicleCommand messages on the command topic
  int kept = 0;               // pairs added to the dataset
  int clamped = 0;            // kept pairs whose command had a field clamped into range
  int extra_answers = 0;      // further commands in an already answered window (ignored)
  int unpaired_commands = 0;  // commands in no state's window (before the first state, too late, ...)
  int episodes = 0;           // episodes in the dataset
  std::map<std::string, int> skipped_states;  // reason -> number of states skipped for it
  std::vector<std::string> warnings;          // e.g. paired by receive time (for ROS_WARN)
  int skipped() const;
  // One line: "kept K of S states (E episodes); skipped: N no answering command within 0.02 s, ...".
  std::string summary() const;
};

// Reads one bag. Throws std::runtime_error naming the file for a missing, corrupt or unindexed
// bag (with the `rosbag reindex` hint), a topic with no messages, a topic of another type, a bag
// whose state and command stamps are on different clocks (mixed clocks: simulated time vs wall
// time, named with the fix; with PairingClock::Receive it is a warning instead), or a bag from
// which no pair could be kept (the report is filled before that last throw).
//
// Mixed clocks are told by each message's stamp minus the time the bag received it: on one
// clock the median of that offset is about the same for both topics; 10 s apart, they are not.
rcbc::data::DemonstrationDataset readVehicleBag(const std::string& path,
                                                const VehiclePairingOptions& options = {},
                                                VehicleBagReport* report = nullptr);

}  // namespace rcbc_ros
