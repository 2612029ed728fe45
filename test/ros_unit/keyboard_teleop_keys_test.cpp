// What the teleop's held keys ask for (no terminal, no roscore).
#include <gtest/gtest.h>

#include "rcbc/ros/keyboard_teleop.h"

namespace {

using Key = rcbc_ros::TeleopKeyState::Key;

TEST(TeleopKeys, NothingHeldBrakesGentlyWithTheWheelCentred) {
  rcbc_ros::KeyboardTeleopParameters p;
  rcbc_ros::TeleopKeyState keys(p);
  const auto c = keys.command(0.0);
  EXPECT_EQ(c.throttle, 0.0);
  EXPECT_DOUBLE_EQ(c.brake, p.release_brake);
  EXPECT_EQ(c.steering, 0.0);
  EXPECT_EQ(c.gear, 0);  // the bridge shifts
}

TEST(TeleopKeys, UpThrottlesUntilTheKeyTimesOut) {
  rcbc_ros::KeyboardTeleopParameters p;
  rcbc_ros::TeleopKeyState keys(p);
  keys.press(Key::Up, 10.0);
  EXPECT_DOUBLE_EQ(keys.command(10.0).throttle, p.throttle);
  EXPECT_DOUBLE_EQ(keys.command(10.0 + p.key_timeout - 0.01).throttle, p.throttle);
  const auto released = keys.command(10.0 + p.key_timeout + 0.01);  // no repeat came: released
  EXPECT_EQ(released.throttle, 0.0);
  EXPECT_DOUBLE_EQ(released.brake, p.release_brake);
}

TEST(TeleopKeys, BrakeWinsOverThrottle) {
  rcbc_ros::KeyboardTeleopParameters p;
  rcbc_ros::TeleopKeyState keys(p);
  keys.press(Key::Up, 1.0);
  keys.press(Key::Space, 1.0);
  const auto c = keys.command(1.0);
  EXPECT_EQ(c.throttle, 0.0);
  EXPECT_DOUBLE_EQ(c.brake, p.brake);
}

TEST(TeleopKeys, SteeringRampsAtTheRateAndReturnsToTheCentre) {
  rcbc_ros::KeyboardTeleopParameters p;
  p.steering_rate = 2.0;
  p.max_steering = 0.5;
  rcbc_ros::TeleopKeyState keys(p);
  keys.command(0.0);
  double t = 0.0;
  double previous = 0.0;
  for (int i = 0; i < 25; ++i) {  // 0.5 s of left at 50 Hz
    t += 0.02;
    keys.press(Key::Left, t);
    const double s = keys.command(t).steering;
    EXPECT_LE(s - previous, p.steering_rate * 0.02 + 1e-12);  // never a jump
    EXPECT_GE(s, previous);
    previous = s;
  }
  EXPECT_DOUBLE_EQ(previous, p.max_steering);  // reached and held at the limit (left = +)
  t += p.key_timeout + 0.02;                   // released
  const double after = keys.command(t).steering;
  EXPECT_LT(after, previous);  // heading back to the centre
  EXPECT_GE(after, 0.0);
  EXPECT_EQ(keys.command(t + 1.0).steering, 0.0);
  keys.press(Key::Left, t + 2.0);
  keys.press(Key::Right, t + 2.0);  // both: no steering
  EXPECT_EQ(keys.command(t + 2.0).steering, 0.0);
  keys.press(Key::Right, t + 3.0);
  EXPECT_LT(keys.command(t + 3.02).steering, 0.0);  // right = -
}

}  // namespace
