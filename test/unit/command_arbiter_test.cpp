// CommandArbiter without ROS: NaN and range checks, the watchdog in simulated time, inputs
// that start expired, two publishers at once, and forgetting on a new race.
#include "rcbc/torcs/command_arbiter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using rcbc::torcs::CommandArbiter;
using rcbc::torcs::CommandArbiterConfig;
using rcbc::torcs::CommandCheck;
using rcbc::torcs::DriveCommand;

namespace {

DriveCommand drive(double steering = 0.2, double throttle = 0.8, int gear = 0) {
  DriveCommand c;
  c.steering = steering;
  c.throttle = throttle;
  c.gear = gear;
  return c;
}

void expectHeld(const CommandArbiter::Decision& d, double brake, int gear) {
  EXPECT_TRUE(d.held);
  EXPECT_EQ(d.action.throttle, 0.0);
  EXPECT_EQ(d.action.steering, 0.0);
  EXPECT_EQ(d.action.clutch, 0.0);
  EXPECT_DOUBLE_EQ(d.action.brake, brake);
  EXPECT_EQ(d.action.gear, gear);
}

}  // namespace

TEST(CommandArbiter, CheckRejectsNonFiniteAndClampsOutOfRange) {
  rcbc::torcs::ScrAction a;
  a.throttle = 0.123;
  std::string why;
  DriveCommand c = drive();
  c.brake = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(rcbc::torcs::checkCommand(c, a, &why), CommandCheck::Rejected);
  EXPECT_NE(why.find("brake is not finite"), std::string::npos) << why;
  EXPECT_EQ(a.throttle, 0.123) << "untouched";
  c = drive(-3.0, 1.5, 9);
  EXPECT_EQ(rcbc::torcs::checkCommand(c, a, &why), CommandCheck::Clamped);
  EXPECT_NE(why.find("steering"), std::string::npos) << "the first clamped field: " << why;
  EXPECT_EQ(a.steering, -1.0);
  EXPECT_EQ(a.throttle, 1.0);
  EXPECT_EQ(a.gear, 6);
  EXPECT_EQ(rcbc::torcs::checkCommand(drive(0.5, 0.5, 0), a, &why), CommandCheck::Accepted);
  EXPECT_EQ(a.gear, 0) << "gear 0 passes: the gearbox shifts";
  EXPECT_DOUBLE_EQ(rcbc::torcs::safeAction(std::nan(""), 3).brake, 1.0);
  EXPECT_EQ(rcbc::torcs::safeAction(1.0, 9).gear, 6);
}

TEST(CommandArbiter, InputsStartExpiredAndTheWatchdogCountsSimulatedTime) {
  CommandArbiter arbiter(CommandArbiterConfig{0.2, 0.5, 0.7});
  expectHeld(arbiter.decide(0.0, 100.0, 1), 0.7, 1);  // nothing received yet
  // A command from before the first state (simulated time -1) counts as stale.
  arbiter.receive(drive(), "/policy", -1.0, 100.0);
  expectHeld(arbiter.decide(0.02, 100.0, 1), 0.7, 1);
  arbiter.receive(drive(0.2, 0.8), "/policy", 0.02, 100.0);
  auto d = arbiter.decide(0.04, 100.0, 2);
  EXPECT_FALSE(d.held);
  EXPECT_EQ(d.action.steering, 0.2);
  EXPECT_EQ(d.action.throttle, 0.8);
  EXPECT_EQ(d.action.gear, 0);
  EXPECT_FALSE(arbiter.decide(0.22, 100.0, 2).held) << "0.2 s old: still fresh";
  EXPECT_NEAR(arbiter.commandAge(), 0.2, 1e-12);
  // However little wall time passed, 0.2 s of simulated time without a command holds the car.
  expectHeld(arbiter.decide(0.24, 100.0, 3), 0.7, 3);
  EXPECT_TRUE(arbiter.watchdogActive());
  EXPECT_EQ(arbiter.counters().watchdog_actions, 3u);
}

TEST(CommandArbiter, ANonFiniteCommandHoldsTheCarUntilAValidOne) {
  CommandArbiter arbiter;
  arbiter.receive(drive(), "/policy", 1.0, 0.0);
  EXPECT_FALSE(arbiter.decide(1.02, 0.0, 2).held);
  DriveCommand bad = drive();
  bad.steering = std::numeric_limits<double>::infinity();
  EXPECT_EQ(arbiter.receive(bad, "/policy", 1.02, 0.0), CommandCheck::Rejected);
  expectHeld(arbiter.decide(1.04, 0.0, 2), 1.0, 2);
  EXPECT_FALSE(arbiter.commandValid());
  EXPECT_NE(arbiter.lastRejectReason().find("steering"), std::string::npos);
  arbiter.receive(drive(-0.1, 0.3), "/policy", 1.04, 0.0);
  EXPECT_FALSE(arbiter.decide(1.06, 0.0, 2).held);
  EXPECT_EQ(arbiter.counters().rejected, 1u);
  EXPECT_EQ(arbiter.counters().commands, 3u);
  EXPECT_EQ(arbiter.receive(drive(5.0, 0.3), "/policy", 1.06, 0.0), CommandCheck::Clamped);
  EXPECT_EQ(arbiter.decide(1.08, 0.0, 2).action.steering, 1.0);
  EXPECT_EQ(arbiter.counters().clamped, 1u);
}

TEST(CommandArbiter, TwoPublishersHoldTheCarUntilOnlyOneIsHeard) {
  CommandArbiter arbiter(CommandArbiterConfig{0.2, 0.5, 1.0});
  arbiter.receive(drive(), "/policy", 1.0, 10.0);
  auto d = arbiter.decide(1.02, 10.0, 1);
  EXPECT_FALSE(d.held);
  EXPECT_FALSE(d.conflict);
  arbiter.receive(drive(-0.5), "/teleop", 1.02, 10.01);
  d = arbiter.decide(1.04, 10.02, 1);
  EXPECT_TRUE(d.held);
  EXPECT_TRUE(d.conflict);
  EXPECT_TRUE(d.conflict_changed);
  EXPECT_EQ(d.heard, "/policy, /teleop");
  EXPECT_EQ(arbiter.conflict(), "/policy, /teleop");
  // Only /policy goes on: /teleop is forgotten once it is both 0.2 s (simulated) and 0.5 s
  // (wall) old, whichever is longer.
  for (int k = 0; k < 20; ++k) arbiter.receive(drive(), "/policy", 1.04 + 0.02 * k, 10.02 + 0.001 * k);
  d = arbiter.decide(1.44, 10.1, 1);
  EXPECT_TRUE(d.conflict) << "simulated time passed, but only 0.1 s of wall time";
  arbiter.receive(drive(), "/policy", 1.44, 10.6);
  d = arbiter.decide(1.46, 10.6, 1);
  EXPECT_FALSE(d.conflict);
  EXPECT_TRUE(d.conflict_changed);
  EXPECT_FALSE(d.held);
  EXPECT_EQ(arbiter.conflict(), "");
  EXPECT_EQ(arbiter.counters().conflict_actions, 2u);
}

TEST(CommandArbiter, ExpireStartsTheNextRaceBrakedAndForceHoldHolds) {
  CommandArbiter arbiter;
  arbiter.receive(drive(), "/policy", 0.5, 0.0);
  EXPECT_FALSE(arbiter.decide(0.52, 0.0, 1).held);
  expectHeld(arbiter.decide(0.52, 0.0, 1, /*force_hold=*/true), 1.0, 1);
  arbiter.expire(false);
  EXPECT_FALSE(arbiter.hasCommand());
  expectHeld(arbiter.decide(0.02, 0.0, 0), 1.0, 0);
  arbiter.receive(drive(), "/teleop", 0.02, 0.0);
  EXPECT_TRUE(arbiter.decide(0.04, 0.0, 1).conflict) << "publishers are remembered across a restart";
  arbiter.expire(true);
  arbiter.receive(drive(), "/teleop", 0.04, 0.0);
  EXPECT_FALSE(arbiter.decide(0.06, 0.0, 1).held) << "TORCS relaunched: publishers forgotten";
}

TEST(CommandArbiter, BadConfigurationIsRefusedNamingTheField) {
  EXPECT_THROW(CommandArbiter(CommandArbiterConfig{0.0, 0.5, 1.0}), std::invalid_argument);
  EXPECT_THROW(CommandArbiter(CommandArbiterConfig{0.2, -1.0, 1.0}), std::invalid_argument);
  try {
    CommandArbiter(CommandArbiterConfig{0.2, 0.5, 1.5});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("timeout_brake"), std::string::npos);
  }
}
