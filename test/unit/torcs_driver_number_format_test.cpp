// SPDX-License-Identifier: GPL-2.0-or-later
// The TORCS module's number formatting (src/torcs_driver/number_format.h) against
// snprintf's %.6g and %.9g, which the stock SCR server's output follows.
#include "../../src/torcs_driver/number_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

namespace {

using rcbc::torcs_driver::formatGeneral;

std::string ours(double v, int p) {
  char buf[40];
  return std::string(buf, static_cast<std::size_t>(formatGeneral(v, p, buf)));
}
std::string printfs(double v, int p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", p, v);
  return buf;
}

TEST(NumberFormat, KnownValues) {
  EXPECT_EQ(ours(0.0, 6), "0");
  EXPECT_EQ(ours(200.0, 6), "200");
  EXPECT_EQ(ours(-1.0, 6), "-1");
  EXPECT_EQ(ours(942.477796, 6), "942.478");
  EXPECT_EQ(ours(0.000123456789, 6), "0.000123457");
  EXPECT_EQ(ours(999999.7, 6), "1e+06");
  EXPECT_EQ(ours(99999.97, 6), "100000");
  EXPECT_EQ(ours(9.9999996, 6), "10");
  EXPECT_EQ(ours(-6.42207e-05, 6), "-6.42207e-05");
  EXPECT_EQ(ours(79.5671768, 9), "79.5671768");
  EXPECT_EQ(ours(std::nan(""), 6), printfs(std::nan(""), 6));
}

TEST(NumberFormat, MatchesPrintfOverManyMagnitudes) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> mant(1.0, 10.0);
  std::uniform_int_distribution<int> expo(-6, 8);
  int mismatches = 0, total = 0;
  for (int p : {6, 9}) {
    for (int i = 0; i < 200000; ++i) {
      double v = mant(rng) * std::pow(10.0, expo(rng));
      if (i % 2) v = -v;
      if (i % 7 == 0) v = std::round(v * 1000) / 1000;  // short decimals, as TORCS floats give
      const std::string a = ours(v, p), b = printfs(v, p);
      ++total;
      if (a != b) ++mismatches;
      EXPECT_EQ(a, b) << "value " << v << " precision " << p;
      if (mismatches > 5) FAIL() << "too many mismatches";
    }
  }
  EXPECT_EQ(mismatches, 0) << "of " << total;
}

}  // namespace
