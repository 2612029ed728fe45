#pragma once
// KeyboardTeleop: a person drives from the terminal (keyboard_teleop_node).
//
// Keys (arrows or WASD): up/w throttle, down/s brake, left/a and right/d steer, space full
// brake, q quit. A terminal reports key presses, not releases, so a key counts as held for
// ~key_timeout after its last byte (key repeat refreshes it); with no pedal key held the car
// brakes gently (~release_brake), and with no steering key held the wheel returns to the
// centre at ~steering_rate. Commands go out on vehicle/command at ~rate Hz of wall time
// (a person drives in real time), stamped ros::Time::now() (the simulated clock under
// use_sim_time), gear 0 (the bridge shifts). The terminal is put in non-canonical, no-echo
// mode and restored on exit, Ctrl-C, SIGTERM and SIGHUP.
#include <termios.h>

#include <string>

#include <ros/ros.h>

#include <rcbc/VehicleCommand.h>

namespace rcbc_ros {

struct KeyboardTeleopParameters {
  double rate = 50.0;          // ~rate (Hz, wall): command rate
  double key_timeout = 0.5;    // ~key_timeout (s): a key counts as held this long after its last repeat
  double throttle = 0.6;       // ~throttle: throttle while up/w is held
  double brake = 1.0;          // ~brake: brake while down/s (or space) is held
  double release_brake = 0.2;  // ~release_brake: brake with no pedal key held
  double max_steering = 0.5;   // ~max_steering: steering while left/right is held (1 = full lock)
  double steering_rate = 2.0;  // ~steering_rate (per s): how fast the wheel turns and returns
};

KeyboardTeleopParameters readKeyboardTeleopParameters(const ros::NodeHandle& nh);

// What the keys held at a given time ask for, without the terminal: testable on its own.
class TeleopKeyState {
 public:
  enum class Key { Up, Down, Left, Right, Space };
  explicit TeleopKeyState(KeyboardTeleopParameters p) : p_(p) {}
  void press(Key key, double now_s);
  // Advances the steering ramp to `now_s` and returns the command (header left empty).
  rcbc::VehicleCommand command(double now_s);

 private:
  bool held(Key key, double now_s) const;
  KeyboardTeleopParameters p_;
  double last_press_[5] = {-1e9, -1e9, -1e9, -1e9, -1e9};
  double steering_ = 0.0;
  double last_update_ = -1.0;
};

class KeyboardTeleop {
 public:
  // Throws std::runtime_error when stdin is not a terminal (rosrun it in a terminal).
  KeyboardTeleop(ros::NodeHandle nh, ros::NodeHandle private_nh);
  ~KeyboardTeleop();  // restores the terminal
  KeyboardTeleop(const KeyboardTeleop&) = delete;
  KeyboardTeleop& operator=(const KeyboardTeleop&) = delete;

  // Reads keys and publishes commands until q, Ctrl-C or ros::ok() turns false. Sends one
  // full-brake command on the way out.
  void run();

 private:
  // Reads what the terminal has; returns false when the person asked to quit.
  bool readKeys(double now_s);

  ros::NodeHandle nh_, private_nh_;
  KeyboardTeleopParameters params_;
  TeleopKeyState keys_;
  ros::Publisher command_pub_;
  std::string pending_;  // bytes of an escape sequence not yet complete
};

}  // namespace rcbc_ros
