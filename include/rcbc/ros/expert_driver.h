#pragma once
// ExpertDriver: the scripted "human-like" demonstrator (paper, section 4.3) of
// expert_driver_node. It turns every vehicle/state into one vehicle/command:
//   - steering toward the track axis from the heading error and the lateral offset, through
//     a first-order low-pass filter and a rate limit (smooth, never bang-bang);
//   - a moderate, deliberately non-optimal cruise speed, lowered ahead of bends from the
//     free distance the central range finders see, held with a filtered P controller on
//     throttle and brake;
//   - gear 0: the bridge's automatic gearbox shifts.
// Each command carries the stamp of the state it answers (the bridge's synchronous mode
// waits for exactly that answer).
#include <cstdint>
#include <string>

#include <ros/ros.h>

#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

namespace rcbc_ros {

struct ExpertDriverParameters {
  double target_speed = 19.44;           // ~target_speed (m/s): cruise speed, 70 km/h
  double min_corner_speed = 11.0;        // ~min_corner_speed (m/s): never slower than this in a bend
  double corner_speed_per_metre = 0.25;  // ~corner_speed_per_metre (m/s per m of free distance ahead)
  double heading_gain = 1.0;             // ~heading_gain (rad of wheel per rad of heading error)
  double position_gain = 0.35;           // ~position_gain (rad of wheel per unit of track_position)
  double steering_time_constant = 0.2;   // ~steering_time_constant (s): low-pass of the steering
  double max_steering_rate = 2.0;        // ~max_steering_rate (full locks per second)
  double speed_gain = 0.25;              // ~speed_gain (throttle per m/s of speed error)
  double cruise_throttle = 0.012;        // ~cruise_throttle (throttle per m/s of desired speed, feed-forward)
  double brake_gain = 0.08;              // ~brake_gain (brake per m/s above the target)
  double brake_deadband = 1.0;           // ~brake_deadband (m/s above the target before braking)
  double pedal_time_constant = 0.15;     // ~pedal_time_constant (s): low-pass of throttle and brake
};

// Reads and checks the private parameters; throws std::invalid_argument naming the one
// that is out of range.
ExpertDriverParameters readExpertDriverParameters(const ros::NodeHandle& nh);

// The control law without ROS plumbing, so tests can drive it directly. Keeps the filter
// state between calls.
class ExpertControlLaw {
 public:
  explicit ExpertControlLaw(ExpertDriverParameters p) : p_(p) {}
  // The command answering `state` (header copied from the state). dt comes from the state
  // stamps (20 ms when the stamp does not advance, e.g. the first state).
  rcbc::VehicleCommand compute(const rcbc::VehicleState& state);
  void reset() { has_previous_ = false; }
  // The speed the law aims at for `state` (m/s), for tests and diagnostics.
  double desiredSpeed(const rcbc::VehicleState& state) const;

 private:
  ExpertDriverParameters p_;
  bool has_previous_ = false;
  double previous_stamp_ = 0.0;
  std::uint64_t previous_tick_ = 0;
  double steering_ = 0.0, throttle_ = 0.0, brake_ = 0.0;
};

class ExpertDriver {
 public:
  ExpertDriver(ros::NodeHandle nh, ros::NodeHandle private_nh);

 private:
  void stateCallback(const rcbc::VehicleState::ConstPtr& msg);

  ros::NodeHandle nh_, private_nh_;
  ExpertControlLaw law_;
  ros::Subscriber state_sub_;
  ros::Publisher command_pub_;
};

}  // namespace rcbc_ros
