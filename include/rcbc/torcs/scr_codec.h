#pragma once
// SCR (Simulated Car Racing championship, arXiv 1304.1672) text protocol: parse and format.
// This is THE one place where SCR units become SI: speeds arrive in km/h and leave as m/s;
// steering is the normalised SCR command (+1 full left), convertible to radians with
// kScrSteerFullLockRad. Everything else SCR sends is already SI (m, s, rad, rad/s) except
// the engine speed (SCR "rpm", kept as sent and named so), damage (points), fuel (litres).
//
// Parsing is strict: a malformed or non-finite number, a wrong count of values for a known
// group, unbalanced parentheses, a duplicate or a missing mandatory group is an error whose
// message says what and where (byte offset). Nothing is ever silently read as 0. Unknown
// groups are kept by name with their raw tokens.
#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rcbc::torcs {

inline constexpr double kKmhToMps = 1.0 / 3.6;
// The car's steering lock in SCR: a steer command of 1 turns the front wheels 0.366519 rad
// (21 degrees) to the left. Defined by the SCR server (steerLock of car1-trb1).
inline constexpr double kScrSteerFullLockRad = 0.366519;
inline constexpr int kScrTrackSensors = 19;
inline constexpr int kScrOpponentSensors = 36;
inline constexpr int kScrFocusSensors = 5;
inline constexpr int kScrWheels = 4;

inline double steeringToRadians(double scr_steer) { return scr_steer * kScrSteerFullLockRad; }
inline double steeringFromRadians(double rad) { return rad / kScrSteerFullLockRad; }

// One SCR state in SI units. Field comments give the SCR group name and its unit after
// conversion.
struct ScrState {
  double angle_rad = 0.0;                          // angle: car heading vs track axis (rad)
  double current_lap_time_s = 0.0;                 // curLapTime (s; negative before the first start line)
  double damage = 0.0;                             // damage (points, grows on collisions)
  double distance_from_start_m = 0.0;              // distFromStart (m along the track from the line)
  double distance_raced_m = 0.0;                   // distRaced (m since the race started)
  std::array<double, kScrFocusSensors> focus_m{};  // focus (m; -1 when out of range)
  double fuel_l = 0.0;                             // fuel (litres)
  int gear = 0;                                    // gear (-1 reverse, 0 neutral, 1..6)
  double last_lap_time_s = 0.0;                    // lastLapTime (s; 0 before the first lap completes)
  std::array<double, kScrOpponentSensors> opponents_m{};  // opponents (m per 10° sector; 200 none)
  int race_position = 0;                                  // racePos
  double engine_rpm = 0.0;                                // rpm (revolutions per minute)
  double speed_x_mps = 0.0;  // speedX (km/h in SCR, m/s here), along the car's axis
  double speed_y_mps = 0.0;  // speedY (m/s), lateral
  double speed_z_mps = 0.0;  // speedZ (m/s), vertical
  std::array<double, kScrTrackSensors> track_edges_m{};  // track (m to the edge, <=200; -1 off track)
  double track_position = 0.0;                           // trackPos (0 axis, +1 left edge, -1 right edge)
  std::array<double, kScrWheels> wheel_spin_rad_s{};     // wheelSpinVel (rad/s) FL FR RL RR
  double z_m = 0.0;                                      // z (m, car's height above the track surface)

  // Our server's extra groups; standard SCR servers do not send them.
  bool has_tick = false;
  std::uint64_t tick = 0;  // (tick N): game tick counter, +1 per 20 ms of simulated time
  bool has_pose = false;
  double pose_x_m = 0.0, pose_y_m = 0.0, pose_yaw_rad = 0.0;  // (pose X Y YAW), track frame

  // Groups this codec does not know, in order of appearance: name and raw value tokens.
  std::vector<std::pair<std::string, std::vector<std::string>>> unknown_groups;
};

// The one list of SCR state groups, in the order the stock server sends them, then our two
// extras. parseState and formatState go by it, and so does the TORCS module's state, so a
// group is named, counted and converted in this one place.
enum class ScrGroupKind {
  Reals,    // `count` real numbers (the state's std::array or double member)
  Integer,  // one integer (gear, racePos)
  Tick,     // (tick N): present when has_tick
  Pose,     // (pose X Y YAW): present when has_pose
};
struct ScrStateGroup {
  std::string_view name;
  ScrGroupKind kind;
  int count;           // values in the group
  bool mandatory;      // every SCR server sends it (a state without it does not parse)
  double wire_per_si;  // value on the wire = SI value * wire_per_si (km/h per m/s for speeds)
  double si_per_wire;  // its inverse, as the parser applies it
  // Reals: the first of `count` values in a state (the same member for const access).
  double* (*reals)(ScrState&);
  // Integer: the value in a state.
  int* (*integer)(ScrState&);
};
extern const ScrStateGroup kScrStateGroups[];
extern const int kScrStateGroupCount;

// Calls visit(group, values, count) for every group of `state` that a server sends, in wire
// order and wire units (speeds in km/h; integers as whole doubles; tick and pose only when
// has_tick / has_pose). `values` is valid during the call only.
template <typename Visit>
void forEachScrGroup(const ScrState& state, Visit&& visit);

// Result of a parse: ok, or what went wrong and where (byte offset into the input).
struct ScrParseStatus {
  bool ok = true;
  std::string message;
  std::size_t offset = 0;
  explicit operator bool() const { return ok; }
};

class ScrParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses a state datagram into `state` (reusing its storage: no allocation on the hot path
// when no unknown group appears). Trailing whitespace and NUL bytes are ignored. On error,
// `state` holds partial data and must not be used.
ScrParseStatus parseState(std::string_view text, ScrState& state);
// Same, throwing ScrParseError with the status message.
ScrState parseStateOrThrow(std::string_view text);
// Formats a state as an SCR server would (km/h on the wire; tick/pose only when has_*, then
// unknown groups). parseState(formatState(s)) reproduces s exactly (shortest round-trip
// number formatting). Used by test servers and the fuzz round-trip check.
void formatState(const ScrState& state, std::string& out);
std::string formatState(const ScrState& state);

// A control action. Ranges are checked by formatAction.
struct ScrAction {
  double steering = 0.0;   // steer: [-1, 1], +1 full left (see kScrSteerFullLockRad)
  double throttle = 0.0;   // accel: [0, 1]
  double brake = 0.0;      // brake: [0, 1]
  double clutch = 0.0;     // clutch: [0, 1]
  int gear = 1;            // gear: -1 (reverse) .. 6
  double focus_deg = 0.0;  // focus: direction of the focus sensors, [-90, 90] degrees (outside: none)
  int meta = 0;            // meta: 1 asks the server to restart the race
};

// "(accel a)(brake b)(clutch c)(gear g)(steer s)(focus f)(meta m)". Throws
// std::invalid_argument naming the field when a value is non-finite or out of range
// (callers clamp first: a clamp does not catch NaN, this does).
void formatAction(const ScrAction& action, std::string& out);
std::string formatAction(const ScrAction& action);
// Strict parse of an action string. Missing keys keep the SCR defaults (0, gear 1);
// `focus` accepts 1..5 values (snakeoil sends 5) and keeps the first. Values must be finite
// and in range; an unknown or duplicate key is an error.
ScrParseStatus parseAction(std::string_view text, ScrAction& action);

// What a stock-compatible parse (parseActionAsStock) corrected in one action. Each kind is
// what the stock SCR server does silently.
enum class ScrActionCorrection : int {
  AccelClamped,   // accel outside [0, 1]: clamped
  BrakeClamped,   // brake outside [0, 1]: clamped
  ClutchClamped,  // clutch outside [0, 1]: clamped
  SteerClamped,   // steer outside [-1, 1]: clamped
  GearClamped,    // gear outside [-1, 6] or not an integer: clamped, truncated towards 0
  FocusIgnored,   // focus outside [-90, 90]: no focus reading (the focus sensors read -1)
  MetaIgnored,    // meta other than 0 or 1: taken as 0 (no restart)
  UnknownKey,     // a group the protocol does not define: ignored
  DuplicateKey,   // a key given twice: the first value counts
};
inline constexpr int kScrActionCorrectionKinds = 9;
// "accel clamped", "focus outside [-90, 90]: no focus reading", ...
const char* toString(ScrActionCorrection kind);

struct ScrActionCorrections {
  std::array<bool, kScrActionCorrectionKinds> seen{};  // by ScrActionCorrection
  // The value as sent (for UnknownKey/DuplicateKey: the key), for logs.
  std::array<std::string, kScrActionCorrectionKinds> value;
  bool any() const;
  bool has(ScrActionCorrection kind) const { return seen[static_cast<int>(kind)]; }
};

// An action as the stock SCR server takes it: values clamped into their ranges, focus
// outside +-90 kept as sent (it means "no focus reading"), unknown keys ignored, each kind
// noted in `corrections`. Fails only when the datagram cannot be parsed (malformed groups or
// numbers) or carries a non-finite value (NaN, inf): the caller then applies a safe action.
ScrParseStatus parseActionAsStock(std::string_view text, ScrAction& action,
                                  ScrActionCorrections& corrections);

// The 19 range-finder angles of the stock clients: -90..+90 degrees in steps of 10.
std::array<double, kScrTrackSensors> defaultTrackSensorAngles();
// "<client_id>(init a1 ... a19)", angles in degrees within [-180, 180].
std::string formatInit(const std::array<double, kScrTrackSensors>& angles_deg,
                       std::string_view client_id = "SCR");
// Parses an init string (what a server does); client_id receives the prefix.
ScrParseStatus parseInit(std::string_view text, std::string& client_id,
                         std::array<double, kScrTrackSensors>& angles_deg);

// What kind of datagram the server sent.
enum class ScrMessageKind { Identified, Restart, Shutdown, State, Unknown };
// "***identified***", "***restart***", "***shutdown***" (trailing whitespace/NUL ignored),
// State for anything starting with '(' (to be parsed), Unknown otherwise.
ScrMessageKind classifyMessage(std::string_view text);
const char* toString(ScrMessageKind kind);

template <typename Visit>
void forEachScrGroup(const ScrState& state, Visit&& visit) {
  double wire[kScrOpponentSensors];  // the largest group
  // The accessors take a mutable state (parseState writes through them); nothing is written here.
  ScrState& s = const_cast<ScrState&>(state);
  for (int k = 0; k < kScrStateGroupCount; ++k) {
    const ScrStateGroup& g = kScrStateGroups[k];
    switch (g.kind) {
      case ScrGroupKind::Reals: {
        const double* v = g.reals(s);
        for (int i = 0; i < g.count; ++i) wire[i] = g.wire_per_si == 1.0 ? v[i] : v[i] * g.wire_per_si;
        break;
      }
      case ScrGroupKind::Integer:
        wire[0] = *g.integer(s);
        break;
      case ScrGroupKind::Tick:
        if (!state.has_tick) continue;
        wire[0] = static_cast<double>(state.tick);
        break;
      case ScrGroupKind::Pose:
        if (!state.has_pose) continue;
        wire[0] = state.pose_x_m;
        wire[1] = state.pose_y_m;
        wire[2] = state.pose_yaw_rad;
        break;
    }
    visit(g, static_cast<const double*>(wire), g.count);
  }
}

}  // namespace rcbc::torcs
