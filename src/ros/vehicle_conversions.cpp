#include "rcbc/ros/vehicle_conversions.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rcbc_ros {

using rcbc::torcs::ScrAction;
using rcbc::torcs::ScrState;

void toMsg(const ScrState& state, rcbc::VehicleState& msg, std::uint64_t fallback_tick) {
  msg.tick = state.has_tick ? state.tick : fallback_tick;
  msg.angle = state.angle_rad;
  msg.track_position = state.track_position;
  msg.speed_x = state.speed_x_mps;
  msg.speed_y = state.speed_y_mps;
  msg.speed_z = state.speed_z_mps;
  msg.track_edges.assign(state.track_edges_m.begin(), state.track_edges_m.end());
  msg.wheel_spin.assign(state.wheel_spin_rad_s.begin(), state.wheel_spin_rad_s.end());
  msg.rpm = state.engine_rpm;
  msg.gear = static_cast<std::int8_t>(state.gear);
  msg.distance_raced = state.distance_raced_m;
  msg.distance_from_start = state.distance_from_start_m;
  msg.damage = state.damage;
  msg.current_lap_time = state.current_lap_time_s;
  msg.last_lap_time = state.last_lap_time_s;
  msg.has_pose = state.has_pose;
  msg.x = state.has_pose ? state.pose_x_m : 0.0;
  msg.y = state.has_pose ? state.pose_y_m : 0.0;
  msg.yaw = state.has_pose ? state.pose_yaw_rad : 0.0;
}

ScrState fromMsg(const rcbc::VehicleState& msg) {
  ScrState s;
  if (msg.track_edges.size() != s.track_edges_m.size())
    throw std::invalid_argument("VehicleState.track_edges holds " + std::to_string(msg.track_edges.size()) +
                                " values, expected " + std::to_string(s.track_edges_m.size()));
  if (msg.wheel_spin.size() != s.wheel_spin_rad_s.size())
    throw std::invalid_argument("VehicleState.wheel_spin holds " + std::to_string(msg.wheel_spin.size()) +
                                " values, expected " + std::to_string(s.wheel_spin_rad_s.size()));
  s.has_tick = true;
  s.tick = msg.tick;
  s.angle_rad = msg.angle;
  s.track_position = msg.track_position;
  s.speed_x_mps = msg.speed_x;
  s.speed_y_mps = msg.speed_y;
  s.speed_z_mps = msg.speed_z;
  std::copy(msg.track_edges.begin(), msg.track_edges.end(), s.track_edges_m.begin());
  std::copy(msg.wheel_spin.begin(), msg.wheel_spin.end(), s.wheel_spin_rad_s.begin());
  s.engine_rpm = msg.rpm;
  s.gear = msg.gear;
  s.distance_raced_m = msg.distance_raced;
  s.distance_from_start_m = msg.distance_from_start;
  s.damage = msg.damage;
  s.current_lap_time_s = msg.current_lap_time;
  s.last_lap_time_s = msg.last_lap_time;
  s.has_pose = msg.has_pose;
  s.pose_x_m = msg.x;
  s.pose_y_m = msg.y;
  s.pose_yaw_rad = msg.yaw;
  return s;
}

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

CommandCheck checkCommand(const rcbc::VehicleCommand& command, ScrAction& action, std::string* reason) {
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
  action.gear = static_cast<int>(clampField(command.gear, kMinGear, kMaxGear, "gear", clamped, reason));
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
  a.gear = std::clamp(gear, kMinGear, kMaxGear);
  return a;
}

int automaticGear(int current_gear, double rpm) {
  // SimpleDriver (SCR championship C++ client): gearUp / gearDown per gear 1..6.
  static constexpr double kUp[6] = {5000, 6000, 6000, 6500, 7000, 0};
  static constexpr double kDown[6] = {0, 2500, 3000, 3000, 3500, 3500};
  if (current_gear < 1) return 1;
  const int g = std::min(current_gear, kMaxGear);
  if (g < kMaxGear && rpm >= kUp[g - 1]) return g + 1;
  if (g > 1 && rpm <= kDown[g - 1]) return g - 1;
  return g;
}

}  // namespace rcbc_ros
