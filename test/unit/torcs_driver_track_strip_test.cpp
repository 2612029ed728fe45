// SPDX-License-Identifier: GPL-2.0-or-later
// The range-finder geometry of the TORCS module (src/torcs_driver/track_strip.h), checked
// against closed-form answers on synthetic circuits. The header needs no TORCS headers.
#include "../../src/torcs_driver/track_strip.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using rcbc::torcs_driver::TrackStrip;
using rcbc::torcs_driver::Vec2;

constexpr double kPi = 3.14159265358979323846;

// A ring driven counter-clockwise: left border = inner circle.
TrackStrip ring(double r_in, double r_out, int sections) {
  TrackStrip s;
  for (int i = 0; i < sections; ++i) {
    const double a = 2 * kPi * i / sections;
    s.addCrossSection({r_in * std::cos(a), r_in * std::sin(a)}, {r_out * std::cos(a), r_out * std::sin(a)});
  }
  return s;
}

// First hit of ray p + t d with the ring's circles; -1 for a grazing ray (ambiguous).
double ringDistance(Vec2 p, double heading, double r_in, double r_out) {
  const Vec2 d{std::cos(heading), std::sin(heading)};
  const double b = p.x * d.x + p.y * d.y;
  const double pp = p.x * p.x + p.y * p.y;
  const double t_out = -b + std::sqrt(b * b - (pp - r_out * r_out));
  const double closest = std::sqrt(std::max(0.0, pp - b * b));
  if (std::fabs(closest - r_in) < 0.1) return -1.0;
  const double disc = b * b - (pp - r_in * r_in);
  if (disc > 0) {
    const double t1 = -b - std::sqrt(disc);
    if (t1 > 0) return std::min(t1, t_out);
  }
  return t_out;
}

TEST(TrackStrip, RingSideAndForwardDistances) {
  const TrackStrip s = ring(40, 50, 720);
  const Vec2 p{45, 0};
  const int cell = s.locate(p, 0);
  ASSERT_GE(cell, 0);
  const double heading = kPi / 2;                                      // along the track, counter-clockwise
  EXPECT_NEAR(s.castRay(p, heading + kPi / 2, cell, 200), 5.0, 1e-3);  // left: inner edge
  EXPECT_NEAR(s.castRay(p, heading - kPi / 2, cell, 200), 5.0, 1e-3);  // right: outer edge
  const double ahead = std::sqrt(50.0 * 50.0 - 45.0 * 45.0);           // chord to the outer wall
  EXPECT_NEAR(s.castRay(p, heading, cell, 200), ahead, 0.01);
  EXPECT_NEAR(s.castRay(p, heading + kPi, cell, 200), ahead, 0.01);  // backwards, through earlier cells
  EXPECT_NEAR(s.castRay(p, heading, cell, 10.0), 10.0, 1e-12);       // capped at the range
}

TEST(TrackStrip, MatchesClosedFormOnRandomRays) {
  const double r_in = 30, r_out = 42;
  const TrackStrip s = ring(r_in, r_out, 1440);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  int checked = 0;
  double worst = 0;
  for (int k = 0; k < 5000; ++k) {
    const double r = r_in + 0.2 + (r_out - r_in - 0.4) * u(rng);
    const double a = 2 * kPi * u(rng);
    const Vec2 p{r * std::cos(a), r * std::sin(a)};
    const double heading = 2 * kPi * u(rng);
    const double want = ringDistance(p, heading, r_in, r_out);
    if (want < 0) continue;
    const int cell = s.locate(p, static_cast<int>(a / (2 * kPi) * 1440), 4);
    ASSERT_GE(cell, 0) << "point " << p.x << "," << p.y;
    const double got = s.castRay(p, heading, cell, 200);
    worst = std::max(worst, std::fabs(got - want));
    ++checked;
  }
  EXPECT_GT(checked, 4000);
  // The strip is a polygon inscribed in the circles: a few millimetres off, more only for
  // rays that almost graze the inner circle.
  EXPECT_LT(worst, 0.25);
}

TEST(TrackStrip, LongStraightIsCappedAt200AndSeesTheFarCorner) {
  // A 600 m x 100 m rectangle-like loop of width 10, driven counter-clockwise.
  TrackStrip s;
  auto add = [&](Vec2 centre, Vec2 inward) {  // left = inward (counter-clockwise loop)
    s.addCrossSection(centre + 5.0 * inward, centre + (-5.0) * inward);
  };
  for (int x = 0; x < 600; x += 50) add({double(x), 0}, {0, 1});
  for (int y = 0; y < 100; y += 50) add({600, double(y)}, {-1, 0});
  for (int x = 600; x > 0; x -= 50) add({double(x), 100}, {0, -1});
  for (int y = 100; y > 0; y -= 50) add({0, double(y)}, {1, 0});
  const Vec2 p{100, 0};
  const int cell = s.locate(p, 0);
  ASSERT_TRUE(cell == 1 || cell == 2) << cell;  // on the line between cells 1 and 2
  EXPECT_DOUBLE_EQ(s.castRay(p, 0.0, cell, 200), 200.0);
  // Without the cap, a ray 2 m left of the axis meets the corner cell's left border
  // (550,5)-(595,0) at x = 577.
  EXPECT_NEAR(s.castRay({100, 2}, 0.0, cell, 1000), 477.0, 1e-9);
  EXPECT_NEAR(s.castRay(p, kPi / 2, cell, 200), 5.0, 1e-9);
  EXPECT_NEAR(s.castRay(p, -kPi / 2, cell, 200), 5.0, 1e-9);
}

TEST(TrackStrip, LocateRejectsPointsOffTheSurface) {
  const TrackStrip s = ring(40, 50, 360);
  EXPECT_EQ(s.locate({55, 0}, 0), -1);
  EXPECT_EQ(s.locate({35, 0}, 0), -1);
  EXPECT_GE(s.locate({45, 0.1}, 0), 0);
  EXPECT_EQ(s.castRay({45, 0}, 0.0, -1, 200), -1.0);
}

}  // namespace
