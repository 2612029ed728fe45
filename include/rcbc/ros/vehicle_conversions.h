#pragma once
// rcbc/VehicleState and rcbc/VehicleCommand <-> the SCR types of rcbc::torcs.
// ScrState is already in SI units (scr_codec.h is the one place SCR units become SI), so the
// state conversion is a copy by name. The command conversion is the bridge's safety check:
// a non-finite field rejects the whole command (a clamp would not catch NaN), finite values
// outside their range are clamped, and the outcome says which.
#include <string>

#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

#include "rcbc/torcs/command_arbiter.h"
#include "rcbc/torcs/scr_codec.h"

namespace rcbc_ros {

// Fills every field of `msg` from `state` except the header (the caller stamps it: the
// bridge uses the simulated time of the tick). tick is the state's own tick when it has one,
// otherwise `fallback_tick` (stock SCR servers send none).
void toMsg(const rcbc::torcs::ScrState& state, rcbc::VehicleState& msg, std::uint64_t fallback_tick = 0);
// The inverse, for tests and tools that replay recorded states: fields the message does not
// carry (focus, fuel, opponents, race position, z) are left at their defaults. Throws
// std::invalid_argument when track_edges or wheel_spin does not hold exactly 19 and 4 values.
rcbc::torcs::ScrState fromMsg(const rcbc::VehicleState& msg);

// Command ranges (VehicleCommand.msg).
inline constexpr int kMinGear = rcbc::torcs::kMinCommandGear;
inline constexpr int kMaxGear = rcbc::torcs::kMaxCommandGear;

using rcbc::torcs::CommandCheck;
using rcbc::torcs::safeAction;
using rcbc::torcs::toString;

// The command without ROS, for rcbc::torcs::checkCommand and CommandArbiter.
rcbc::torcs::DriveCommand toDriveCommand(const rcbc::VehicleCommand& command);

// rcbc::torcs::checkCommand on the message: writes the action it asks for into `action`
// (focus and meta 0). On Rejected, `action` is untouched and `reason` names the field; on
// Clamped, `reason` names the first clamped field. Gear 0 is passed through (the bridge's
// gearbox may replace it).
CommandCheck checkCommand(const rcbc::VehicleCommand& command, rcbc::torcs::ScrAction& action,
                          std::string* reason = nullptr);

}  // namespace rcbc_ros
