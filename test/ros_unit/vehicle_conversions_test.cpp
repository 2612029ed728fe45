// rcbc/VehicleState and rcbc/VehicleCommand <-> SCR types (no roscore needed).
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "rcbc/ros/vehicle_conversions.h"

namespace {

using rcbc::torcs::ScrAction;
using rcbc::torcs::ScrState;
using rcbc_ros::CommandCheck;

// A state as our SCR server sends it (km/h on the wire), parsed by the one codec.
ScrState parsedState() {
  std::string text =
      "(angle 0.1)(curLapTime 12.5)(damage 3)(distFromStart 1500.25)(distRaced 321.5)"
      "(fuel 94)(gear 3)(lastLapTime 98.75)"
      "(opponents 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 200 "
      "200 "
      "200 200 200 200 200 200 200 200 200 200 200 200 200)"
      "(racePos 1)(rpm 6123.5)(speedX 72)(speedY -3.6)(speedZ 0.36)"
      "(track 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19)(trackPos -0.25)"
      "(wheelSpinVel 60 61 62 63)(z 0.34)(focus -1 -1 -1 -1 -1)(tick 42)(pose 10.5 -20.25 1.5)";
  return rcbc::torcs::parseStateOrThrow(text);
}

TEST(VehicleConversions, StateIsCopiedInSiUnits) {
  const ScrState s = parsedState();
  rcbc::VehicleState msg;
  rcbc_ros::toMsg(s, msg, 7);
  EXPECT_EQ(msg.tick, 42u);  // the server's own tick wins over the fallback
  EXPECT_DOUBLE_EQ(msg.angle, 0.1);
  EXPECT_DOUBLE_EQ(msg.track_position, -0.25);
  EXPECT_NEAR(msg.speed_x, 20.0, 1e-12);  // 72 km/h
  EXPECT_NEAR(msg.speed_y, -1.0, 1e-12);
  EXPECT_NEAR(msg.speed_z, 0.1, 1e-12);
  ASSERT_EQ(msg.track_edges.size(), 19u);
  EXPECT_DOUBLE_EQ(msg.track_edges.front(), 1.0);
  EXPECT_DOUBLE_EQ(msg.track_edges.back(), 19.0);
  ASSERT_EQ(msg.wheel_spin.size(), 4u);
  EXPECT_DOUBLE_EQ(msg.wheel_spin[3], 63.0);
  EXPECT_DOUBLE_EQ(msg.rpm, 6123.5);
  EXPECT_EQ(msg.gear, 3);
  EXPECT_DOUBLE_EQ(msg.distance_raced, 321.5);
  EXPECT_DOUBLE_EQ(msg.distance_from_start, 1500.25);
  EXPECT_DOUBLE_EQ(msg.damage, 3.0);
  EXPECT_DOUBLE_EQ(msg.current_lap_time, 12.5);
  EXPECT_DOUBLE_EQ(msg.last_lap_time, 98.75);
  EXPECT_TRUE(msg.has_pose);
  EXPECT_DOUBLE_EQ(msg.x, 10.5);
  EXPECT_DOUBLE_EQ(msg.y, -20.25);
  EXPECT_DOUBLE_EQ(msg.yaw, 1.5);
}

TEST(VehicleConversions, StockServerStateUsesFallbackTickAndNoPose) {
  ScrState s = parsedState();
  s.has_tick = false;
  s.has_pose = false;
  rcbc::VehicleState msg;
  rcbc_ros::toMsg(s, msg, 7);
  EXPECT_EQ(msg.tick, 7u);
  EXPECT_FALSE(msg.has_pose);
  EXPECT_EQ(msg.x, 0.0);
  EXPECT_EQ(msg.yaw, 0.0);
}

TEST(VehicleConversions, StateRoundTripsThroughTheMessage) {
  const ScrState s = parsedState();
  rcbc::VehicleState msg;
  rcbc_ros::toMsg(s, msg);
  const ScrState back = rcbc_ros::fromMsg(msg);
  EXPECT_EQ(back.tick, s.tick);
  EXPECT_EQ(back.track_edges_m, s.track_edges_m);
  EXPECT_EQ(back.wheel_spin_rad_s, s.wheel_spin_rad_s);
  EXPECT_DOUBLE_EQ(back.speed_x_mps, s.speed_x_mps);
  EXPECT_EQ(back.gear, s.gear);
  EXPECT_DOUBLE_EQ(back.pose_yaw_rad, s.pose_yaw_rad);
}

TEST(VehicleConversions, FromMsgRejectsWrongSensorCounts) {
  rcbc::VehicleState msg;
  rcbc_ros::toMsg(parsedState(), msg);
  msg.track_edges.pop_back();
  EXPECT_THROW(rcbc_ros::fromMsg(msg), std::invalid_argument);
  rcbc_ros::toMsg(parsedState(), msg);
  msg.wheel_spin.push_back(1.0);
  EXPECT_THROW(rcbc_ros::fromMsg(msg), std::invalid_argument);
}

rcbc::VehicleCommand command(double steering, double throttle, double brake, double clutch, int gear) {
  rcbc::VehicleCommand c;
  c.steering = steering;
  c.throttle = throttle;
  c.brake = brake;
  c.clutch = clutch;
  c.gear = static_cast<std::int8_t>(gear);
  return c;
}

TEST(VehicleConversions, InRangeCommandIsAcceptedUnchanged) {
  ScrAction a;
  std::string reason = "stale";
  EXPECT_EQ(rcbc_ros::checkCommand(command(-0.5, 0.75, 0.0, 0.25, 4), a, &reason), CommandCheck::Accepted);
  EXPECT_DOUBLE_EQ(a.steering, -0.5);
  EXPECT_DOUBLE_EQ(a.throttle, 0.75);
  EXPECT_DOUBLE_EQ(a.brake, 0.0);
  EXPECT_DOUBLE_EQ(a.clutch, 0.25);
  EXPECT_EQ(a.gear, 4);
  EXPECT_EQ(a.meta, 0);
  EXPECT_TRUE(reason.empty());
  // The result is an action the codec accepts as is.
  EXPECT_NO_THROW(rcbc::torcs::formatAction(a));
}

TEST(VehicleConversions, OutOfRangeCommandIsClampedAndNamed) {
  ScrAction a;
  std::string reason;
  EXPECT_EQ(rcbc_ros::checkCommand(command(3.0, 1.5, -0.2, 2.0, 9), a, &reason), CommandCheck::Clamped);
  EXPECT_DOUBLE_EQ(a.steering, 1.0);
  EXPECT_DOUBLE_EQ(a.throttle, 1.0);
  EXPECT_DOUBLE_EQ(a.brake, 0.0);
  EXPECT_DOUBLE_EQ(a.clutch, 1.0);
  EXPECT_EQ(a.gear, 6);
  EXPECT_NE(reason.find("steering"), std::string::npos) << reason;
  EXPECT_EQ(rcbc_ros::checkCommand(command(-7.0, 0, 0, 0, -5), a, &reason), CommandCheck::Clamped);
  EXPECT_DOUBLE_EQ(a.steering, -1.0);
  EXPECT_EQ(a.gear, -1);
  EXPECT_NO_THROW(rcbc::torcs::formatAction(a));
}

TEST(VehicleConversions, NonFiniteCommandIsRejectedAndLeavesTheActionAlone) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const rcbc::VehicleCommand bad[] = {command(nan, 0, 0, 0, 1), command(0, inf, 0, 0, 1),
                                      command(0, 0, -inf, 0, 1), command(0, 0, 0, nan, 1)};
  const char* names[] = {"steering", "throttle", "brake", "clutch"};
  for (int i = 0; i < 4; ++i) {
    ScrAction a;
    a.throttle = 0.5;  // must survive
    std::string reason;
    EXPECT_EQ(rcbc_ros::checkCommand(bad[i], a, &reason), CommandCheck::Rejected) << names[i];
    EXPECT_DOUBLE_EQ(a.throttle, 0.5);
    EXPECT_NE(reason.find(names[i]), std::string::npos) << reason;
  }
}

TEST(VehicleConversions, SafeActionBrakesWithTheWheelCentred) {
  const ScrAction a = rcbc_ros::safeAction(0.8, 3);
  EXPECT_EQ(a.steering, 0.0);
  EXPECT_EQ(a.throttle, 0.0);
  EXPECT_DOUBLE_EQ(a.brake, 0.8);
  EXPECT_EQ(a.gear, 3);
  EXPECT_DOUBLE_EQ(rcbc_ros::safeAction(std::nan(""), 1).brake, 1.0);
  EXPECT_DOUBLE_EQ(rcbc_ros::safeAction(5.0, 9).brake, 1.0);
  EXPECT_EQ(rcbc_ros::safeAction(1.0, 9).gear, 6);
}

}  // namespace
