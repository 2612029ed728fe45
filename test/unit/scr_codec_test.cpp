#include "rcbc/torcs/scr_codec.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

using namespace rcbc::torcs;

namespace {

std::string repeat(const std::string& v, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += (i ? " " : "") + v;
  return out;
}

// A state as the stock SCR server prints it (values from a car in lap 1 of g-track-1), with
// one opponent 23.4 m away in sector 17 and the other 35 sectors empty (200 m).
std::string stockState() {
  std::string opponents;
  for (int i = 0; i < 36; ++i) opponents += (i ? " " : "") + std::string(i == 17 ? "23.4" : "200");
  return "(angle 0.00364229)(curLapTime 10.184)(damage 0)(distFromStart 152.876)(distRaced 158.211)"
         "(focus -1 -1 -1 -1 -1)(fuel 93.8553)(gear 3)(lastLapTime 0)(opponents " +
         opponents +
         ")(racePos 1)(rpm 7289.67)(speedX 108)(speedY -0.36)(speedZ -0.0612)"
         "(track 4.00106 4.0623 4.25791 4.61779 5.22198 6.22245 8.01032 11.6045 22.7181 200 "
         "21.0123 11.2876 7.95012 6.32211 5.37744 4.83111 4.50123 4.32877 4.27331)"
         "(trackPos -0.333453)(wheelSpinVel 95.2 95.1 96.3 96.25)(z 0.336431)";
}

std::string withGroupReplaced(const std::string& s, const std::string& name, const std::string& replacement) {
  const std::size_t start = s.find("(" + name + " ");
  EXPECT_NE(start, std::string::npos) << name;
  const std::size_t end = s.find(')', start);
  return s.substr(0, start) + replacement + s.substr(end + 1);
}

}  // namespace

TEST(ScrCodec, ParsesAFullStockStateInSiUnits) {
  ScrState s;
  ScrParseStatus st = parseState(stockState(), s);
  ASSERT_TRUE(st.ok) << st.message;
  EXPECT_DOUBLE_EQ(s.angle_rad, 0.00364229);
  EXPECT_DOUBLE_EQ(s.current_lap_time_s, 10.184);
  EXPECT_DOUBLE_EQ(s.distance_from_start_m, 152.876);
  EXPECT_DOUBLE_EQ(s.distance_raced_m, 158.211);
  EXPECT_DOUBLE_EQ(s.fuel_l, 93.8553);
  EXPECT_EQ(s.gear, 3);
  EXPECT_EQ(s.race_position, 1);
  EXPECT_DOUBLE_EQ(s.engine_rpm, 7289.67);
  EXPECT_DOUBLE_EQ(s.speed_x_mps, 30.0);  // 108 km/h
  EXPECT_DOUBLE_EQ(s.speed_y_mps, -0.1);  // -0.36 km/h
  EXPECT_NEAR(s.speed_z_mps, -0.0612 / 3.6, 1e-15);
  EXPECT_DOUBLE_EQ(s.track_edges_m[0], 4.00106);
  EXPECT_DOUBLE_EQ(s.track_edges_m[9], 200.0);
  EXPECT_DOUBLE_EQ(s.track_edges_m[18], 4.27331);
  EXPECT_DOUBLE_EQ(s.opponents_m[17], 23.4);
  EXPECT_DOUBLE_EQ(s.opponents_m[0], 200.0);
  EXPECT_DOUBLE_EQ(s.opponents_m[35], 200.0);
  EXPECT_DOUBLE_EQ(s.focus_m[4], -1.0);
  EXPECT_DOUBLE_EQ(s.track_position, -0.333453);
  EXPECT_DOUBLE_EQ(s.wheel_spin_rad_s[3], 96.25);
  EXPECT_DOUBLE_EQ(s.z_m, 0.336431);
  EXPECT_FALSE(s.has_tick);  // a stock server sends neither tick nor pose
  EXPECT_FALSE(s.has_pose);
  EXPECT_TRUE(s.unknown_groups.empty());
}

TEST(ScrCodec, ReadsOurTickAndPoseGroups) {
  ScrState s;
  ASSERT_TRUE(parseState(stockState() + "(tick 18446744073709551615)(pose 12.5 -3.25 1.5707)", s).ok);
  ASSERT_TRUE(s.has_tick);
  EXPECT_EQ(s.tick, 18446744073709551615ULL);
  ASSERT_TRUE(s.has_pose);
  EXPECT_DOUBLE_EQ(s.pose_x_m, 12.5);
  EXPECT_DOUBLE_EQ(s.pose_y_m, -3.25);
  EXPECT_DOUBLE_EQ(s.pose_yaw_rad, 1.5707);
  // Reusing the struct for a stock state clears the optional groups.
  ASSERT_TRUE(parseState(stockState(), s).ok);
  EXPECT_FALSE(s.has_tick);
  EXPECT_FALSE(s.has_pose);
}

TEST(ScrCodec, AcceptsGroupsInAnyOrderWithSpacesAndTrailingNul) {
  std::string text = stockState();
  // Move the first group to the end, add blanks between groups and the stock server's NUL.
  const std::size_t first_end = text.find(')') + 1;
  text = text.substr(first_end) + "  \n" + text.substr(0, first_end) + " ";
  text.push_back('\0');
  ScrState s;
  ScrParseStatus st = parseState(text, s);
  ASSERT_TRUE(st.ok) << st.message;
  EXPECT_DOUBLE_EQ(s.angle_rad, 0.00364229);
}

TEST(ScrCodec, MissingMandatoryGroupIsAnErrorNamingIt) {
  ScrState s;
  const std::string text = withGroupReplaced(stockState(), "trackPos", "");
  ScrParseStatus st = parseState(text, s);
  ASSERT_FALSE(st.ok);
  EXPECT_NE(st.message.find("'trackPos' is missing"), std::string::npos) << st.message;
  EXPECT_THROW(parseStateOrThrow(text), ScrParseError);
}

TEST(ScrCodec, MalformedNumberIsAnErrorNotZero) {
  ScrState s;
  s.speed_x_mps = 42.0;
  const std::string text = withGroupReplaced(stockState(), "speedX", "(speedX 1.2.3)");
  ScrParseStatus st = parseState(text, s);
  ASSERT_FALSE(st.ok);
  EXPECT_NE(st.message.find("'speedX'"), std::string::npos) << st.message;
  EXPECT_NE(st.message.find("'1.2.3'"), std::string::npos) << st.message;
  EXPECT_EQ(st.offset, text.find("1.2.3"));
  for (const char* bad :
       {"(speedX )", "(speedX abc)", "(speedX 1e)", "(speedX 0x10)", "(speedX 5km)", "(speedX --1)"}) {
    EXPECT_FALSE(parseState(withGroupReplaced(stockState(), "speedX", bad), s).ok) << bad;
  }
  // Ordinary spellings of numbers are accepted.
  for (const char* good : {"(speedX -0)", "(speedX 1e2)", "(speedX +3.5)", "(speedX .5)", "(speedX 7.)"}) {
    EXPECT_TRUE(parseState(withGroupReplaced(stockState(), "speedX", good), s).ok) << good;
  }
}

TEST(ScrCodec, NonFiniteValuesAreRejected) {
  // Decision: a NaN or infinity in a state is an error (the datagram is dropped and counted
  // by the client); letting it through would poison a learner's observation.
  ScrState s;
  for (const char* bad :
       {"(angle nan)", "(angle NaN)", "(angle inf)", "(angle -infinity)", "(angle 1e999)"}) {
    ScrParseStatus st = parseState(withGroupReplaced(stockState(), "angle", bad), s);
    EXPECT_FALSE(st.ok) << bad;
    EXPECT_NE(st.message.find("not a finite number"), std::string::npos) << st.message;
  }
}

TEST(ScrCodec, WrongValueCountIsAnError) {
  ScrState s;
  ScrParseStatus st =
      parseState(withGroupReplaced(stockState(), "track", "(track " + repeat("5", 18) + ")"), s);
  ASSERT_FALSE(st.ok);
  EXPECT_NE(st.message.find("'track' has 18 value(s), expected 19"), std::string::npos) << st.message;
  st = parseState(withGroupReplaced(stockState(), "wheelSpinVel", "(wheelSpinVel 1 2 3 4 5)"), s);
  ASSERT_FALSE(st.ok);
  EXPECT_NE(st.message.find("more than 4"), std::string::npos) << st.message;
  st = parseState(withGroupReplaced(stockState(), "angle", "(angle 0.1 0.2)"), s);
  EXPECT_FALSE(st.ok);
  st = parseState(withGroupReplaced(stockState(), "opponents", "(opponents " + repeat("200", 35) + ")"), s);
  EXPECT_FALSE(st.ok);
  st = parseState(stockState() + "(pose 1 2)", s);
  EXPECT_FALSE(st.ok);
  EXPECT_FALSE(parseState(withGroupReplaced(stockState(), "gear", "(gear 2.5)"), s).ok);
  EXPECT_TRUE(parseState(withGroupReplaced(stockState(), "gear", "(gear 2.0)"), s).ok);
  EXPECT_FALSE(parseState(stockState() + "(tick -1)", s).ok);
  EXPECT_FALSE(parseState(stockState() + "(tick 1.5)", s).ok);
}

TEST(ScrCodec, UnbalancedParenthesesAndStrayTextAreErrors) {
  ScrState s;
  const std::string full = stockState();
  EXPECT_FALSE(parseState(full.substr(0, full.size() - 1), s).ok);  // last group not closed
  EXPECT_FALSE(parseState(full + ")", s).ok);
  EXPECT_FALSE(parseState("(angle (0.1))" + full, s).ok);
  EXPECT_FALSE(parseState(full + "junk", s).ok);
  EXPECT_FALSE(parseState(full + "()", s).ok);
  EXPECT_FALSE(parseState("", s).ok);
  ScrParseStatus nul = parseState(withGroupReplaced(full, "angle", std::string("(angle 0.1\0 )", 13)), s);
  EXPECT_FALSE(nul.ok);
  EXPECT_NE(nul.message.find("'angle'"), std::string::npos) << nul.message;
  ScrParseStatus st = parseState(full + full, s);
  ASSERT_FALSE(st.ok);
  EXPECT_NE(st.message.find("duplicate group 'angle'"), std::string::npos) << st.message;
}

TEST(ScrCodec, UnknownGroupsAreKeptInOrder) {
  ScrState s;
  ASSERT_TRUE(parseState(stockState() + "(weather rain 0.7)(flag)", s).ok);
  ASSERT_EQ(s.unknown_groups.size(), 2u);
  EXPECT_EQ(s.unknown_groups[0].first, "weather");
  EXPECT_EQ(s.unknown_groups[0].second, (std::vector<std::string>{"rain", "0.7"}));
  EXPECT_EQ(s.unknown_groups[1].first, "flag");
  EXPECT_TRUE(s.unknown_groups[1].second.empty());
}

TEST(ScrCodec, StateFormatRoundTrip) {
  ScrState s = parseStateOrThrow(stockState() + "(tick 77)(pose 1 2 3)(extra a b)");
  ScrState again = parseStateOrThrow(formatState(s));
  EXPECT_EQ(again.tick, 77u);
  EXPECT_DOUBLE_EQ(again.speed_x_mps, s.speed_x_mps);
  EXPECT_DOUBLE_EQ(again.speed_y_mps, s.speed_y_mps);
  EXPECT_EQ(again.track_edges_m, s.track_edges_m);
  EXPECT_EQ(again.opponents_m, s.opponents_m);
  EXPECT_EQ(again.gear, 3);
  EXPECT_DOUBLE_EQ(again.pose_yaw_rad, 3.0);
  EXPECT_EQ(again.unknown_groups, s.unknown_groups);
  // The wire carries km/h.
  EXPECT_NE(formatState(s).find("(speedX 108)"), std::string::npos) << formatState(s);
}

TEST(ScrCodec, OneGroupTableNamesCountsOrdersAndConvertsEveryGroup) {
  // Every mandatory group, removed, makes the parse fail naming it; every group of the table
  // is written by formatState, in table order, with its value count.
  const ScrState s = parseStateOrThrow(stockState() + "(tick 9)(pose 1 2 3)");
  const std::string text = formatState(s);
  std::size_t at = 0;
  int mandatory = 0;
  for (int k = 0; k < kScrStateGroupCount; ++k) {
    const ScrStateGroup& g = kScrStateGroups[k];
    const std::size_t found = text.find("(" + std::string(g.name) + " ", at);
    ASSERT_NE(found, std::string::npos) << g.name << " missing or out of table order in " << text;
    at = found;
    const std::size_t end = text.find(')', found);
    const std::string body = text.substr(found, end - found);
    EXPECT_EQ(static_cast<int>(std::count(body.begin(), body.end(), ' ')), g.count) << body;
    if (g.mandatory) {
      ++mandatory;
      ScrState t;
      const ScrParseStatus st = parseState(withGroupReplaced(stockState(), std::string(g.name), ""), t);
      EXPECT_FALSE(st.ok) << g.name;
      EXPECT_NE(st.message.find("'" + std::string(g.name) + "' is missing"), std::string::npos) << st.message;
    }
  }
  EXPECT_EQ(mandatory, 19) << "the SCR manual's 19 groups";
  // The visitor hands out wire units: km/h for the speeds, SI otherwise.
  int visited = 0;
  forEachScrGroup(s, [&](const ScrStateGroup& g, const double* v, int) {
    ++visited;
    if (g.name == "speedX") {
      EXPECT_DOUBLE_EQ(v[0], 108.0);
    }
    if (g.name == "gear") {
      EXPECT_EQ(v[0], 3.0);
    }
    if (g.name == "tick") {
      EXPECT_EQ(v[0], 9.0);
    }
  });
  EXPECT_EQ(visited, kScrStateGroupCount);
  ScrState no_extras = s;
  no_extras.has_tick = no_extras.has_pose = false;
  visited = 0;
  forEachScrGroup(no_extras, [&](const ScrStateGroup&, const double*, int) { ++visited; });
  EXPECT_EQ(visited, kScrStateGroupCount - 2) << "tick and pose only when the state has them";
}

TEST(ScrCodec, ActionFormatAndParseRoundTrip) {
  ScrAction a;
  a.steering = -0.25;
  a.throttle = 0.8125;
  a.brake = 0.0;
  a.clutch = 0.5;
  a.gear = 4;
  a.focus_deg = -30.0;
  a.meta = 0;
  const std::string text = formatAction(a);
  EXPECT_EQ(text, "(accel 0.8125)(brake 0)(clutch 0.5)(gear 4)(steer -0.25)(focus -30)(meta 0)");
  ScrAction b;
  ScrParseStatus st = parseAction(text, b);
  ASSERT_TRUE(st.ok) << st.message;
  EXPECT_EQ(b.steering, a.steering);
  EXPECT_EQ(b.throttle, a.throttle);
  EXPECT_EQ(b.clutch, a.clutch);
  EXPECT_EQ(b.gear, a.gear);
  EXPECT_EQ(b.focus_deg, a.focus_deg);
  // Arbitrary doubles survive exactly (shortest round-trip formatting).
  a.steering = 0.1 + 0.2;
  a.throttle = 1.0 / 3.0;
  ASSERT_TRUE(parseAction(formatAction(a), b).ok);
  EXPECT_EQ(b.steering, a.steering);
  EXPECT_EQ(b.throttle, a.throttle);
}

TEST(ScrCodec, ActionParseDefaultsAndSnakeoilFocus) {
  ScrAction b;
  b.gear = 5;
  ASSERT_TRUE(parseAction("(steer 0.5)(focus -90 -45 0 45 90)(meta 1)", b).ok);
  EXPECT_EQ(b.gear, 1);  // SCR default for a missing key
  EXPECT_EQ(b.throttle, 0.0);
  EXPECT_EQ(b.steering, 0.5);
  EXPECT_EQ(b.focus_deg, -90.0);
  EXPECT_EQ(b.meta, 1);
  EXPECT_FALSE(parseAction("(steer nan)", b).ok);
  EXPECT_FALSE(parseAction("(steer 1.5)", b).ok);
  EXPECT_FALSE(parseAction("(gear 7)", b).ok);
  EXPECT_FALSE(parseAction("(gear 1.5)", b).ok);
  EXPECT_FALSE(parseAction("(accel 0.5)(accel 0.6)", b).ok);
  EXPECT_FALSE(parseAction("(nitro 1)", b).ok);
}

TEST(ScrCodec, StockParseClampsIgnoresUnknownKeysAndKeepsAnOutOfRangeFocus) {
  using K = rcbc::torcs::ScrActionCorrection;
  ScrAction a;
  rcbc::torcs::ScrActionCorrections c;
  // What the SCR Java client and sloppy clients send: focus 360, accel 1.2, a key of their own.
  ScrParseStatus st = parseActionAsStock(
      "(accel 1.2)(brake -0.5)(clutch 3)(gear 9)(steer -4)(focus 360)(meta 7)(driver bob 1)", a, c);
  ASSERT_TRUE(st.ok) << st.message;
  EXPECT_EQ(a.throttle, 1.0);
  EXPECT_EQ(a.brake, 0.0);
  EXPECT_EQ(a.clutch, 1.0);
  EXPECT_EQ(a.gear, 6);
  EXPECT_EQ(a.steering, -1.0);
  EXPECT_EQ(a.focus_deg, 360.0) << "kept: outside [-90, 90] means no focus reading";
  EXPECT_EQ(a.meta, 0);
  for (K k : {K::AccelClamped, K::BrakeClamped, K::ClutchClamped, K::GearClamped, K::SteerClamped,
              K::FocusIgnored, K::MetaIgnored, K::UnknownKey})
    EXPECT_TRUE(c.has(k)) << rcbc::torcs::toString(k);
  EXPECT_FALSE(c.has(K::DuplicateKey));
  EXPECT_EQ(c.value[static_cast<int>(K::AccelClamped)], "1.2");
  EXPECT_EQ(c.value[static_cast<int>(K::FocusIgnored)], "360");
  EXPECT_EQ(c.value[static_cast<int>(K::UnknownKey)], "driver");

  // Gear: truncated towards zero, then clamped; a duplicate key keeps the first value.
  ASSERT_TRUE(parseActionAsStock("(gear 2.7)(accel 0.5)(accel 0.9)(gear -3)", a, c).ok);
  EXPECT_EQ(a.gear, 2);
  EXPECT_EQ(a.throttle, 0.5);
  EXPECT_TRUE(c.has(K::GearClamped));
  EXPECT_TRUE(c.has(K::DuplicateKey));
  EXPECT_EQ(c.value[static_cast<int>(K::DuplicateKey)], "accel");

  // A valid action corrects nothing and equals the strict parse.
  ScrAction strict;
  const std::string ok = "(accel 0.8)(brake 0)(clutch 0)(gear 3)(steer 0.1)(focus -45)(meta 0)";
  ASSERT_TRUE(parseActionAsStock(ok, a, c).ok);
  ASSERT_TRUE(parseAction(ok, strict).ok);
  EXPECT_FALSE(c.any());
  EXPECT_EQ(a.throttle, strict.throttle);
  EXPECT_EQ(a.gear, strict.gear);
  EXPECT_EQ(a.focus_deg, strict.focus_deg);

  // Only what cannot be parsed, or is not finite, fails: the server brakes instead.
  for (const char* bad :
       {"(accel nan)", "(steer inf)", "(focus -inf)", "(accel 1", "garbage", "(accel x)", "(gear)", ""})
    EXPECT_FALSE(parseActionAsStock(bad, a, c).ok) << bad;
}

TEST(ScrCodec, ActionFormatRejectsNonFiniteAndOutOfRange) {
  ScrAction a;
  a.steering = std::nan("");
  try {
    formatAction(a);
    FAIL() << "NaN steering was formatted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("steering"), std::string::npos) << e.what();
  }
  a.steering = 1.0001;
  EXPECT_THROW(formatAction(a), std::invalid_argument);
  a.steering = 0.0;
  a.throttle = -0.1;
  EXPECT_THROW(formatAction(a), std::invalid_argument);
  a.throttle = 0.0;
  a.brake = INFINITY;
  EXPECT_THROW(formatAction(a), std::invalid_argument);
  a.brake = 0.0;
  a.gear = 7;
  EXPECT_THROW(formatAction(a), std::invalid_argument);
  a.gear = -1;
  EXPECT_NO_THROW(formatAction(a));
  a.meta = 2;
  EXPECT_THROW(formatAction(a), std::invalid_argument);
}

TEST(ScrCodec, InitStringAndControlMessages) {
  const std::string init = formatInit(defaultTrackSensorAngles());
  EXPECT_EQ(init, "SCR(init -90 -80 -70 -60 -50 -40 -30 -20 -10 0 10 20 30 40 50 60 70 80 90)");
  std::string id;
  std::array<double, kScrTrackSensors> angles{};
  ASSERT_TRUE(parseInit(init, id, angles).ok);
  EXPECT_EQ(id, "SCR");
  EXPECT_EQ(angles, defaultTrackSensorAngles());
  EXPECT_FALSE(parseInit("SCR(init 1 2 3)", id, angles).ok);
  EXPECT_FALSE(parseInit("(init " + repeat("0", 19) + ")", id, angles).ok);
  auto bad = defaultTrackSensorAngles();
  bad[3] = 270.0;
  EXPECT_THROW(formatInit(bad), std::invalid_argument);
  EXPECT_THROW(formatInit(defaultTrackSensorAngles(), "my id"), std::invalid_argument);

  EXPECT_EQ(classifyMessage("***identified***"), ScrMessageKind::Identified);
  EXPECT_EQ(classifyMessage(std::string("***restart***\0", 14)), ScrMessageKind::Restart);
  EXPECT_EQ(classifyMessage("***shutdown***\n"), ScrMessageKind::Shutdown);
  EXPECT_EQ(classifyMessage(stockState()), ScrMessageKind::State);
  EXPECT_EQ(classifyMessage("hello"), ScrMessageKind::Unknown);
  EXPECT_EQ(classifyMessage(""), ScrMessageKind::Unknown);
}

TEST(ScrCodec, SteeringScaleToRadians) {
  EXPECT_DOUBLE_EQ(steeringToRadians(1.0), 0.366519);
  EXPECT_DOUBLE_EQ(steeringToRadians(-0.5), -0.1832595);
  EXPECT_DOUBLE_EQ(steeringFromRadians(0.366519), 1.0);
  EXPECT_DOUBLE_EQ(kKmhToMps * 36.0, 10.0);
}
