// Gearbox: the shift table of the SCR sample driver and the 10-tick hysteresis, the one
// gearbox of TorcsEnv (training) and TorcsBridge (deployment).
#include "rcbc/torcs/gearbox.h"

#include <gtest/gtest.h>

#include "rcbc/torcs/scr_codec.h"

using rcbc::torcs::Gearbox;

TEST(Gearbox, ShiftPointsOneGearAtATime) {
  EXPECT_EQ(Gearbox::shiftPoint(0, 900), 1);    // neutral: engage first
  EXPECT_EQ(Gearbox::shiftPoint(-1, 3000), 1);  // reverse: engage first
  EXPECT_EQ(Gearbox::shiftPoint(1, 4999), 1);
  EXPECT_EQ(Gearbox::shiftPoint(1, 5000), 2);
  EXPECT_EQ(Gearbox::shiftPoint(3, 6500), 4);
  EXPECT_EQ(Gearbox::shiftPoint(3, 2900), 2);
  EXPECT_EQ(Gearbox::shiftPoint(6, 9000), 6);  // top gear stays
  EXPECT_EQ(Gearbox::shiftPoint(6, 3400), 5);
  EXPECT_EQ(Gearbox::shiftPoint(1, 100), 1);   // first never drops to neutral
  EXPECT_EQ(Gearbox::shiftPoint(9, 9000), 6);  // a nonsense gear is capped
}

TEST(Gearbox, AtMostOneShiftEveryTenTicks) {
  Gearbox box;
  // Race start in neutral: first at once.
  EXPECT_EQ(box.gearFor(0, 800, 1), 1);
  // TORCS engages it a few ticks later; high rpm meanwhile does not shift yet.
  EXPECT_EQ(box.gearFor(0, 800, 2), 1);
  EXPECT_EQ(box.gearFor(1, 7000, 5), 1);
  EXPECT_EQ(box.gearFor(1, 7000, 10), 1);
  EXPECT_EQ(box.gearFor(1, 7000, 11), 2) << "10 ticks after the last shift";
  // The state still shows gear 1 (not engaged yet): no second up-shift to 2 again or 3.
  for (std::uint64_t t = 12; t < 21; ++t) EXPECT_EQ(box.gearFor(1, 7000, t), 2) << t;
  EXPECT_EQ(box.gearFor(2, 6500, 21), 3);
  // Down-shifts obey the same spacing.
  EXPECT_EQ(box.gearFor(3, 2000, 25), 3);
  EXPECT_EQ(box.gearFor(3, 2000, 31), 2);
  EXPECT_EQ(box.gear(), 2);
}

TEST(Gearbox, ANewRaceStartsAfresh) {
  Gearbox box;
  EXPECT_EQ(box.gearFor(0, 800, 1), 1);
  EXPECT_EQ(box.gearFor(4, 7000, 500), 5);
  // Ticks count from 1 again after a restart: the engaged gear is taken as it is.
  EXPECT_EQ(box.gearFor(0, 800, 1), 1);
  box.reset();
  EXPECT_EQ(box.gearFor(3, 4000, 7), 3);
  // From a state: its tick, or the fallback for servers without (tick N).
  rcbc::torcs::ScrState s;
  s.gear = 3;
  s.engine_rpm = 7000;
  s.has_tick = true;
  s.tick = 17;
  EXPECT_EQ(box.gearFor(s, 999), 4);
  s.has_tick = false;
  box.reset();
  EXPECT_EQ(box.gearFor(s, 40), 4) << "the first call may shift at once";
  s.gear = 4;
  EXPECT_EQ(box.gearFor(s, 45), 4);
  EXPECT_EQ(box.gearFor(s, 50), 5);
}
