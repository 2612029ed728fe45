#include "rcbc/ros/keyboard_teleop.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "rcbc/ros/private_parameters.h"

namespace rcbc_ros {

namespace {

constexpr const char* kWhere = "the node's private parameters (rosrun ... _name:=value)";

// The terminal settings to restore; file-scope so signal handlers can reach them
// (tcsetattr is async-signal-safe).
termios g_saved_termios;
std::atomic<bool> g_termios_saved{false};

void restoreTerminal() {
  if (g_termios_saved.exchange(false)) ::tcsetattr(STDIN_FILENO, TCSANOW, &g_saved_termios);
}

extern "C" void onTerminatingSignal(int sig) {
  restoreTerminal();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

const char* kHelp =
    "keyboard_teleop: drive with the arrows or WASD\n"
    "  up / w     throttle            down / s   brake\n"
    "  left / a   steer left          right / d  steer right\n"
    "  space      full brake          q          quit (Ctrl-C too)\n"
    "Releasing the pedal keys brakes gently; releasing the steering keys centres the wheel.\n";

}  // namespace

KeyboardTeleopParameters readKeyboardTeleopParameters(const ros::NodeHandle& nh) {
  KeyboardTeleopParameters p;
  readInRange(nh, "rate", p.rate, 1.0, 1000.0, "Hz", kWhere);
  readInRange(nh, "key_timeout", p.key_timeout, 0.02, 5.0, "s", kWhere);
  readInRange(nh, "throttle", p.throttle, 0.0, 1.0, "", kWhere);
  readInRange(nh, "brake", p.brake, 0.0, 1.0, "", kWhere);
  readInRange(nh, "release_brake", p.release_brake, 0.0, 1.0, "", kWhere);
  readInRange(nh, "max_steering", p.max_steering, 0.0, 1.0, "", kWhere);
  readInRange(nh, "steering_rate", p.steering_rate, 0.01, 100.0, "1/s", kWhere);
  return p;
}

void TeleopKeyState::press(Key key, double now_s) { last_press_[static_cast<int>(key)] = now_s; }

bool TeleopKeyState::held(Key key, double now_s) const {
  return now_s - last_press_[static_cast<int>(key)] <= p_.key_timeout;
}

rcbc::VehicleCommand TeleopKeyState::command(double now_s) {
  const double dt = last_update_ < 0 ? 0.0 : std::max(0.0, now_s - last_update_);
  last_update_ = now_s;
  const bool left = held(Key::Left, now_s), right = held(Key::Right, now_s);
  const double target = left == right ? 0.0 : (left ? p_.max_steering : -p_.max_steering);
  const double step = p_.steering_rate * dt;
  steering_ = std::clamp(target, steering_ - step, steering_ + step);

  rcbc::VehicleCommand c;
  c.steering = steering_;
  c.clutch = 0.0;
  c.gear = 0;  // the bridge's automatic gearbox
  if (held(Key::Space, now_s) || held(Key::Down, now_s)) {
    c.throttle = 0.0;
    c.brake = p_.brake;
  } else if (held(Key::Up, now_s)) {
    c.throttle = p_.throttle;
    c.brake = 0.0;
  } else {
    c.throttle = 0.0;
    c.brake = p_.release_brake;  // releasing the keys brakes
  }
  return c;
}

KeyboardTeleop::KeyboardTeleop(ros::NodeHandle nh, ros::NodeHandle private_nh)
    : nh_(nh), private_nh_(private_nh), params_(readKeyboardTeleopParameters(private_nh)), keys_(params_) {
  if (!::isatty(STDIN_FILENO))
    throw std::runtime_error(
        "stdin is not a terminal: run `rosrun rcbc keyboard_teleop_node` in a terminal (or roslaunch in the "
        "foreground)");
  termios raw;
  if (::tcgetattr(STDIN_FILENO, &g_saved_termios) != 0)
    throw std::runtime_error("cannot read the terminal settings of stdin");
  raw = g_saved_termios;
  raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);  // ISIG stays: Ctrl-C still interrupts
  raw.c_cc[VMIN] = 0;
  raw.c_cc[VTIME] = 0;
  g_termios_saved = true;
  std::atexit(restoreTerminal);
  std::signal(SIGTERM, onTerminatingSignal);
  std::signal(SIGHUP, onTerminatingSignal);
  std::signal(SIGQUIT, onTerminatingSignal);
  if (::tcsetattr(STDIN_FILENO, TCSANOW, &raw) != 0) {
    g_termios_saved = false;
    throw std::runtime_error("cannot switch the terminal to key-by-key input");
  }
  command_pub_ = nh_.advertise<rcbc::VehicleCommand>("vehicle/command", 10);
  std::fputs(kHelp, stderr);
}

KeyboardTeleop::~KeyboardTeleop() { restoreTerminal(); }

bool KeyboardTeleop::readKeys(double now_s) {
  char buf[64];
  ssize_t n;
  while ((n = ::read(STDIN_FILENO, buf, sizeof buf)) > 0) pending_.append(buf, static_cast<std::size_t>(n));
  using Key = TeleopKeyState::Key;
  std::size_t i = 0;
  while (i < pending_.size()) {
    const char c = pending_[i];
    if (c == '\x1b') {
      if (i + 2 >= pending_.size()) break;  // incomplete escape sequence: wait for the rest
      if (pending_[i + 1] == '[') {
        switch (pending_[i + 2]) {
          case 'A':
            keys_.press(Key::Up, now_s);
            break;
          case 'B':
            keys_.press(Key::Down, now_s);
            break;
          case 'C':
            keys_.press(Key::Right, now_s);
            break;
          case 'D':
            keys_.press(Key::Left, now_s);
            break;
          default:
            break;
        }
      }
      i += 3;
      continue;
    }
    switch (c) {
      case 'w':
      case 'W':
        keys_.press(Key::Up, now_s);
        break;
      case 's':
      case 'S':
        keys_.press(Key::Down, now_s);
        break;
      case 'a':
      case 'A':
        keys_.press(Key::Left, now_s);
        break;
      case 'd':
      case 'D':
        keys_.press(Key::Right, now_s);
        break;
      case ' ':
        keys_.press(Key::Space, now_s);
        break;
      case 'q':
      case 'Q':
      case '\x03':
        pending_.clear();
        return false;
      default:
        break;
    }
    ++i;
  }
  pending_.erase(0, i);
  if (pending_.size() > 16) pending_.clear();  // garbage: never grow
  return true;
}

void KeyboardTeleop::run() {
  ros::WallRate rate(params_.rate);
  while (ros::ok()) {
    const double now = ros::WallTime::now().toSec();
    if (!readKeys(now)) break;
    rcbc::VehicleCommand c = keys_.command(now);
    c.header.stamp = ros::Time::now();
    command_pub_.publish(c);
    ros::spinOnce();
    rate.sleep();
  }
  rcbc::VehicleCommand stop;
  stop.header.stamp = ros::Time::now();
  stop.brake = 1.0;
  command_pub_.publish(stop);
  ros::WallDuration(0.1).sleep();  // let it leave before the node goes
  restoreTerminal();
}

}  // namespace rcbc_ros
