// Fuzz target for the SCR codec: every parser must either fail with a message or produce
// values that are finite, in range, and survive a format/parse round trip.
// libFuzzer: see test/fuzz/CMakeLists.txt; the corpus replay runs as an ordinary test.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "rcbc/torcs/scr_codec.h"

using namespace rcbc::torcs;

namespace {

[[noreturn]] void fail(const std::string& what) {
#ifdef RCBC_FUZZ_REPLAY
  throw std::logic_error(what);  // the replay test reports it with the input's file name
#else
  std::fprintf(stderr, "scr_parser_fuzz: invariant violated: %s\n", what.c_str());
  std::abort();
#endif
}

void check(bool ok, const char* what) {
  if (!ok) fail(what);
}

bool close(double a, double b) {
  // The km/h <-> m/s conversion may move a value by an ulp or two.
  return a == b || std::fabs(a - b) <= 1e-12 * std::max(std::fabs(a), std::fabs(b));
}

template <std::size_t N>
bool allFinite(const std::array<double, N>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

void checkState(std::string_view text) {
  ScrState s;
  const ScrParseStatus st = parseState(text, s);
  if (!st) {
    check(!st.message.empty(), "a failed state parse has an empty message");
    check(st.offset <= text.size(), "a state parse error offset lies beyond the input");
    return;
  }
  check(std::isfinite(s.angle_rad) && std::isfinite(s.speed_x_mps) && std::isfinite(s.speed_y_mps) &&
            std::isfinite(s.speed_z_mps) && std::isfinite(s.track_position) && std::isfinite(s.engine_rpm) &&
            std::isfinite(s.damage) && std::isfinite(s.z_m) && std::isfinite(s.fuel_l),
        "a parsed scalar is not finite");
  check(allFinite(s.track_edges_m) && allFinite(s.opponents_m) && allFinite(s.focus_m) &&
            allFinite(s.wheel_spin_rad_s),
        "a parsed array value is not finite");
  ScrState again;
  const std::string formatted = formatState(s);
  const ScrParseStatus st2 = parseState(formatted, again);
  if (!st2) fail("formatState output does not parse: " + st2.message + " in: " + formatted.substr(0, 200));
  check(close(again.speed_x_mps, s.speed_x_mps) && close(again.speed_y_mps, s.speed_y_mps) &&
            close(again.speed_z_mps, s.speed_z_mps),
        "speed changed in a format/parse round trip");
  check(again.angle_rad == s.angle_rad && again.track_edges_m == s.track_edges_m &&
            again.opponents_m == s.opponents_m && again.gear == s.gear &&
            again.race_position == s.race_position,
        "a value changed in a format/parse round trip");
  check(again.has_tick == s.has_tick && again.tick == s.tick && again.has_pose == s.has_pose &&
            again.pose_yaw_rad == s.pose_yaw_rad,
        "tick or pose changed in a format/parse round trip");
  check(again.unknown_groups == s.unknown_groups, "unknown groups changed in a format/parse round trip");
}

void checkAction(std::string_view text) {
  ScrAction a;
  const ScrParseStatus st = parseAction(text, a);
  if (!st) return;
  std::string formatted;
  try {
    formatAction(a, formatted);  // a parsed action is in range by contract
  } catch (const std::invalid_argument& e) {
    fail(std::string("a parsed action does not format: ") + e.what());
  }
  ScrAction b;
  check(parseAction(formatted, b).ok, "formatAction output does not parse");
  check(a.steering == b.steering && a.throttle == b.throttle && a.brake == b.brake && a.clutch == b.clutch &&
            a.gear == b.gear && a.focus_deg == b.focus_deg && a.meta == b.meta,
        "an action changed in a format/parse round trip");
}

void checkInit(std::string_view text) {
  std::string id;
  std::array<double, kScrTrackSensors> angles{};
  if (!parseInit(text, id, angles)) return;
  check(allFinite(angles), "a parsed init angle is not finite");
  std::string formatted;
  try {
    formatted = formatInit(angles, id);
  } catch (const std::invalid_argument&) {
    return;  // ids with '(' are legal to parse but not to send; nothing to compare
  }
  std::string id2;
  std::array<double, kScrTrackSensors> angles2{};
  check(parseInit(formatted, id2, angles2).ok && id2 == id && angles2 == angles,
        "an init string changed in a format/parse round trip");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  (void)toString(classifyMessage(text));
  checkState(text);
  checkAction(text);
  checkInit(text);
  return 0;
}
