#include "rcbc/torcs/command_arbiter.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rcbc::torcs {

const char* toString(CommandCheck check) {
  switch (check) {
    case CommandCheck::Accepted:
      return "accepted";
    case CommandCheck::Clamped:
      return "clamped";
    case CommandCheck::Rejected:
      return "rejected";
  }
  return "?";
}

namespace {

// Clamps `value` into [lo, hi]; notes the first clamped field.
double clampField(double value, double lo, double hi, const char* name, bool& clamped, std::string* reason) {
  if (value >= lo && value <= hi) return value;
  if (!clamped && reason)
    *reason = std::string(name) + " " + std::to_string(value) + " outside [" + std::to_string(lo) + ", " +
              std::to_string(hi) + "]";
  clamped = true;
  return std::clamp(value, lo, hi);
}

}  // namespace

CommandCheck checkCommand(const DriveCommand& command, ScrAction& action, std::string* reason) {
  // isfinite first: NaN compares false with everything, so a range check alone lets it through.
  const struct {
    const char* name;
    double value;
  } fields[] = {{"steering", command.steering},
                {"throttle", command.throttle},
                {"brake", command.brake},
                {"clutch", command.clutch}};
  for (const auto& f : fields) {
    if (!std::isfinite(f.value)) {
      if (reason) *reason = std::string(f.name) + " is not finite (" + std::to_string(f.value) + ")";
      return CommandCheck::Rejected;
    }
  }
  bool clamped = false;
  if (reason) reason->clear();
  action.steering = clampField(command.steering, -1.0, 1.0, "steering", clamped, reason);
  action.throttle = clampField(command.throttle, 0.0, 1.0, "throttle", clamped, reason);
  action.brake = clampField(command.brake, 0.0, 1.0, "brake", clamped, reason);
  action.clutch = clampField(command.clutch, 0.0, 1.0, "clutch", clamped, reason);
  action.gear =
      static_cast<int>(clampField(command.gear, kMinCommandGear, kMaxCommandGear, "gear", clamped, reason));
  action.focus_deg = 0.0;
  action.meta = 0;
  return clamped ? CommandCheck::Clamped : CommandCheck::Accepted;
}

ScrAction safeAction(double brake, int gear) {
  ScrAction a;
  a.steering = 0.0;
  a.throttle = 0.0;
  a.brake = std::clamp(std::isfinite(brake) ? brake : 1.0, 0.0, 1.0);
  a.clutch = 0.0;
  a.gear = std::clamp(gear, kMinCommandGear, kMaxCommandGear);
  return a;
}

CommandArbiter::CommandArbiter(CommandArbiterConfig config) : config_(config) {
  if (!(config_.command_timeout_s > 0) || !std::isfinite(config_.command_timeout_s))
    throw std::invalid_argument("CommandArbiter: command_timeout_s must be a positive number of seconds");
  if (!(config_.publisher_memory_wall_s >= 0) || !std::isfinite(config_.publisher_memory_wall_s))
    throw std::invalid_argument("CommandArbiter: publisher_memory_wall_s must be >= 0 seconds");
  if (!(config_.timeout_brake >= 0 && config_.timeout_brake <= 1))
    throw std::invalid_argument("CommandArbiter: timeout_brake must be in [0, 1]");
}

CommandCheck CommandArbiter::receive(const DriveCommand& command, const std::string& publisher, double sim_s,
                                     double wall_s) {
  ScrAction action;
  std::string reason;
  const CommandCheck check = checkCommand(command, action, &reason);
  ++counters_.commands;
  has_command_ = true;
  receipt_sim_s_ = sim_s;
  publishers_[publisher] = {sim_s, wall_s};
  if (check == CommandCheck::Rejected) {
    ++counters_.rejected;
    last_reject_reason_ = reason;
    command_valid_ = false;  // held until a valid command comes
  } else {
    if (check == CommandCheck::Clamped) {
      ++counters_.clamped;
      last_clamp_reason_ = reason;
    }
    command_action_ = action;
    command_valid_ = true;
  }
  return check;
}

CommandArbiter::Decision CommandArbiter::decide(double sim_now, double wall_now, int engaged_gear,
                                                bool force_hold) {
  Decision d;
  constexpr double kSlack = 1e-9;
  command_age_s_ = has_command_ ? sim_now - receipt_sim_s_ : -1.0;
  int recent = 0;
  for (auto it = publishers_.begin(); it != publishers_.end();) {
    if (sim_now - it->second.first > config_.command_timeout_s + kSlack &&
        wall_now - it->second.second > config_.publisher_memory_wall_s) {
      it = publishers_.erase(it);
      continue;
    }
    d.heard += (recent++ ? ", " : "") + it->first;
    ++it;
  }
  d.conflict = recent > 1;
  d.conflict_changed = d.conflict != !conflict_.empty();
  conflict_ = d.conflict ? d.heard : "";
  if (d.conflict) ++counters_.conflict_actions;
  d.held = !(has_command_ && command_valid_ && receipt_sim_s_ >= 0 && !d.conflict && !force_hold &&
             command_age_s_ <= config_.command_timeout_s + kSlack);
  watchdog_active_ = d.held;
  if (d.held) {
    ++counters_.watchdog_actions;
    d.action = safeAction(config_.timeout_brake, engaged_gear);
  } else {
    d.action = command_action_;
  }
  return d;
}

void CommandArbiter::expire(bool forget_publishers) {
  has_command_ = false;
  command_valid_ = false;
  receipt_sim_s_ = -1.0;
  if (forget_publishers) publishers_.clear();
}

}  // namespace rcbc::torcs
