#include "rcbc/ros/expert_driver.h"

#include <boost/make_shared.hpp>

#include <algorithm>
#include <cmath>

#include "rcbc/ros/private_parameters.h"
#include "rcbc/torcs/scr_codec.h"

namespace rcbc_ros {

namespace {
constexpr const char* kWhere = "config/expert_driver.yaml or the launch file";
constexpr double kTickSeconds = 0.02;

// First-order low-pass step toward `target` with time constant `tau`.
double lowPass(double current, double target, double tau, double dt) {
  return current + (dt / (tau + dt)) * (target - current);
}
}  // namespace

ExpertDriverParameters readExpertDriverParameters(const ros::NodeHandle& nh) {
  ExpertDriverParameters p;
  readInRange(nh, "target_speed", p.target_speed, 1.0, 90.0, "m/s", kWhere);
  readInRange(nh, "min_corner_speed", p.min_corner_speed, 1.0, 90.0, "m/s", kWhere);
  readInRange(nh, "corner_speed_per_metre", p.corner_speed_per_metre, 0.0, 10.0, "1/s", kWhere);
  readInRange(nh, "heading_gain", p.heading_gain, 0.0, 10.0, "", kWhere);
  readInRange(nh, "position_gain", p.position_gain, 0.0, 10.0, "rad", kWhere);
  readInRange(nh, "steering_time_constant", p.steering_time_constant, 0.0, 5.0, "s", kWhere);
  readInRange(nh, "max_steering_rate", p.max_steering_rate, 0.01, 100.0, "1/s", kWhere);
  readInRange(nh, "speed_gain", p.speed_gain, 0.0, 10.0, "s/m", kWhere);
  readInRange(nh, "cruise_throttle", p.cruise_throttle, 0.0, 1.0, "s/m", kWhere);
  readInRange(nh, "brake_gain", p.brake_gain, 0.0, 10.0, "s/m", kWhere);
  readInRange(nh, "brake_deadband", p.brake_deadband, 0.0, 50.0, "m/s", kWhere);
  readInRange(nh, "pedal_time_constant", p.pedal_time_constant, 0.0, 5.0, "s", kWhere);
  if (p.min_corner_speed > p.target_speed)
    throw std::invalid_argument("parameter " + nh.resolveName("min_corner_speed") + " (" +
                                std::to_string(p.min_corner_speed) + " m/s) exceeds " +
                                nh.resolveName("target_speed") + " (" + std::to_string(p.target_speed) +
                                " m/s); fix it in " + kWhere);
  return p;
}

double ExpertControlLaw::desiredSpeed(const rcbc::VehicleState& state) const {
  // Free distance straight ahead: the widest of the three central range finders (-10, 0,
  // +10 degrees with the default angles); a bend shortens it well before the car gets there.
  double ahead = -1.0;
  const std::size_t n = state.track_edges.size();
  if (n >= 3) {
    const std::size_t mid = n / 2;
    ahead = std::max({state.track_edges[mid - 1], state.track_edges[mid], state.track_edges[mid + 1]});
  }
  if (!(ahead > 0)) return p_.min_corner_speed;  // off track or no sensors: crawl back
  return std::clamp(p_.corner_speed_per_metre * ahead, p_.min_corner_speed, p_.target_speed);
}

rcbc::VehicleCommand ExpertControlLaw::compute(const rcbc::VehicleState& state) {
  const double stamp = state.header.stamp.toSec();
  double dt = kTickSeconds;
  // A new race (tick back to the start) or a jump in time restarts the filters.
  if (has_previous_ &&
      (state.tick < previous_tick_ || stamp < previous_stamp_ || stamp - previous_stamp_ > 1.0))
    has_previous_ = false;
  if (has_previous_ && stamp > previous_stamp_) dt = stamp - previous_stamp_;
  if (!has_previous_) steering_ = throttle_ = brake_ = 0.0;

  // Steering: wheel angle that turns the car back to the axis, in SCR's normalised unit.
  const double wheel_rad = p_.heading_gain * state.angle - p_.position_gain * state.track_position;
  const double target = std::clamp(rcbc::torcs::steeringFromRadians(wheel_rad), -1.0, 1.0);
  const double filtered = lowPass(steering_, target, p_.steering_time_constant, dt);
  const double max_step = p_.max_steering_rate * dt;
  steering_ = std::clamp(filtered, steering_ - max_step, steering_ + max_step);

  // Pedals: feed-forward for the cruise plus a P term, braking only well above the target.
  const double v_desired = desiredSpeed(state);
  const double error = v_desired - state.speed_x;
  double throttle_target = std::clamp(p_.cruise_throttle * v_desired + p_.speed_gain * error, 0.0, 1.0);
  double brake_target = 0.0;
  if (-error > p_.brake_deadband) {
    throttle_target = 0.0;
    brake_target = std::clamp(p_.brake_gain * (-error - p_.brake_deadband), 0.0, 1.0);
  }
  throttle_ = lowPass(throttle_, throttle_target, p_.pedal_time_constant, dt);
  brake_ = lowPass(brake_, brake_target, p_.pedal_time_constant, dt);

  has_previous_ = true;
  previous_stamp_ = stamp;
  previous_tick_ = state.tick;

  rcbc::VehicleCommand cmd;
  cmd.header = state.header;  // the answer to this state (see torcs_bridge.h)
  cmd.steering = steering_;
  cmd.throttle = throttle_;
  cmd.brake = brake_;
  cmd.clutch = 0.0;
  cmd.gear = 0;  // the bridge's automatic gearbox
  return cmd;
}

ExpertDriver::ExpertDriver(ros::NodeHandle nh, ros::NodeHandle private_nh)
    : nh_(nh), private_nh_(private_nh), law_(readExpertDriverParameters(private_nh)) {
  command_pub_ = nh_.advertise<rcbc::VehicleCommand>("vehicle/command", 10);
  // tcpNoDelay: the bridge waits for this answer in synchronous mode.
  state_sub_ = nh_.subscribe("vehicle/state", 10, &ExpertDriver::stateCallback, this,
                             ros::TransportHints().tcpNoDelay());
}

void ExpertDriver::stateCallback(const rcbc::VehicleState::ConstPtr& msg) {
  // A shared pointer: a bridge in this process (nodelets) gets it without serialization.
  command_pub_.publish(boost::make_shared<rcbc::VehicleCommand>(law_.compute(*msg)));
}

}  // namespace rcbc_ros
