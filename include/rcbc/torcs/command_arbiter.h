#pragma once
// CommandArbiter: which action reaches the car, from the drivers' commands (ROS-free; the
// bridge feeds it vehicle/command and asks it once per state).
//
//   - A command with a non-finite field is rejected (a clamp would not catch NaN) and holds
//     the car until a valid one comes; finite fields out of range are clamped (counted).
//   - Watchdog: the car is held (brake `timeout_brake`, wheel centred, clutch released, the
//     engaged gear kept) while no command was ever received, when the latest was rejected, or
//     when it is older than command_timeout_s of simulated time. Inputs start expired: a
//     command received before the first state (simulated time < 0) counts as stale.
//   - Two publishers at once (two names heard within command_timeout_s of simulated time or
//     publisher_memory_wall_s of wall time, whichever is longer: at hundreds of times real time
//     a driver's answers arrive in bursts further apart than the timeout) take turns at the
//     wheel: the car is held until only one is heard.
// Not thread-safe: the bridge holds its mutex around every call.
#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "rcbc/torcs/scr_codec.h"

namespace rcbc::torcs {

// A driver's command (rcbc/VehicleCommand without ROS): steering -1 (full right) .. +1 (full
// left), throttle, brake, clutch 0..1, gear -1..6 (0: the gearbox shifts).
struct DriveCommand {
  double steering = 0.0, throttle = 0.0, brake = 0.0, clutch = 0.0;
  int gear = 0;
};

inline constexpr int kMinCommandGear = -1;
inline constexpr int kMaxCommandGear = 6;

// What checkCommand did with a command.
enum class CommandCheck {
  Accepted,  // every field finite and in range
  Clamped,   // finite, but at least one field was outside its range and was clamped
  Rejected,  // a non-finite field: nothing of this command may reach the car
};
const char* toString(CommandCheck check);

// Checks `command` and writes the action it asks for into `action` (focus and meta 0). On
// Rejected, `action` is untouched and `reason` names the field; on Clamped, `reason` names
// the first clamped field. Gear 0 is passed through (the gearbox may replace it).
CommandCheck checkCommand(const DriveCommand& command, ScrAction& action, std::string* reason = nullptr);

// The action that holds the car: no throttle, `brake` (0..1; NaN: 1) applied, wheel centred,
// clutch released, keeping `gear` (a gear change while braking would only upset the car).
ScrAction safeAction(double brake, int gear);

struct CommandArbiterConfig {
  double command_timeout_s = 0.2;        // simulated time
  double publisher_memory_wall_s = 0.5;  // wall time a publisher counts as present, at least
  double timeout_brake = 1.0;            // the watchdog's brake (0..1)
};

struct CommandArbiterCounters {
  std::uint64_t commands = 0;          // commands received
  std::uint64_t rejected = 0;          // non-finite commands
  std::uint64_t clamped = 0;           // commands with a field clamped into range
  std::uint64_t watchdog_actions = 0;  // actions where the watchdog held the car
  std::uint64_t conflict_actions = 0;  // actions held because two publishers commanded
};

class CommandArbiter {
 public:
  // Throws std::invalid_argument naming a non-positive timeout or a brake outside [0, 1].
  explicit CommandArbiter(CommandArbiterConfig config = {});

  // A command from `publisher` (its name), received when the latest state was at simulated
  // time sim_s (< 0: before the first state) and at wall time wall_s (s, any epoch).
  CommandCheck receive(const DriveCommand& command, const std::string& publisher, double sim_s,
                       double wall_s);

  struct Decision {
    ScrAction action;               // what to send; gear 0 when the command leaves it to the gearbox
    bool held = true;               // the watchdog (or a conflict, or force_hold) holds the car
    bool conflict = false;          // more than one publisher is heard
    bool conflict_changed = false;  // a conflict began or ended with this decision
    std::string heard;              // the publishers heard, ", "-separated
  };
  // The action for the state at simulated time sim_now (wall time wall_now); engaged_gear is
  // the state's gear (kept while holding). force_hold holds the car whatever the commands.
  Decision decide(double sim_now, double wall_now, int engaged_gear, bool force_hold = false);

  // Forgets the latest command (a new race): inputs start expired. With forget_publishers
  // (TORCS gone) the publishers heard are forgotten too.
  void expire(bool forget_publishers);

  const CommandArbiterConfig& config() const { return config_; }
  const CommandArbiterCounters& counters() const { return counters_; }
  bool hasCommand() const { return has_command_; }
  bool commandValid() const { return command_valid_; }
  bool watchdogActive() const { return watchdog_active_; }
  // Simulated age of the latest command at the latest decision; -1 before any command.
  double commandAge() const { return command_age_s_; }
  // The conflicting publishers while a conflict lasts, else "".
  const std::string& conflict() const { return conflict_; }
  const std::string& lastRejectReason() const { return last_reject_reason_; }
  const std::string& lastClampReason() const { return last_clamp_reason_; }

 private:
  CommandArbiterConfig config_;
  CommandArbiterCounters counters_;
  ScrAction command_action_;
  bool has_command_ = false;
  bool command_valid_ = false;
  double receipt_sim_s_ = -1.0;
  // Publisher -> simulated and wall time of its latest command.
  std::map<std::string, std::pair<double, double>> publishers_;
  std::string conflict_;
  bool watchdog_active_ = true;
  double command_age_s_ = -1.0;
  std::string last_reject_reason_, last_clamp_reason_;
};

}  // namespace rcbc::torcs
