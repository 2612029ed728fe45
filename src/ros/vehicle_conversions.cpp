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

rcbc::torcs::DriveCommand toDriveCommand(const rcbc::VehicleCommand& command) {
  rcbc::torcs::DriveCommand c;
  c.steering = command.steering;
  c.throttle = command.throttle;
  c.brake = command.brake;
  c.clutch = command.clutch;
  c.gear = command.gear;
  return c;
}

CommandCheck checkCommand(const rcbc::VehicleCommand& command, ScrAction& action, std::string* reason) {
  return rcbc::torcs::checkCommand(toDriveCommand(command), action, reason);
}

}  // namespace rcbc_ros
