#pragma once
// TorcsEnv's per-step reward and episode-end rules as functions of the SCR state, so a drive
// recorded through ROS (vehicle/state in a bag) is scored exactly as training scores it
// (rcbc_drive_report). TorcsEnv::step documents the conventions (torcs_env.h).
#include "rcbc/torcs/scr_codec.h"

namespace rcbc::envs {

// Reward of the control step that ended in `state` (m/s, per 20 ms): v*cos(angle) -
// |v*sin(angle)| - v*|trackPos| with v = speedX; -1 instead when the damage grew during the
// step (state.damage > previous_damage).
double torcsReward(const torcs::ScrState& state, double previous_damage);

struct TorcsTermination {
  bool off_track = false;    // |trackPos| > 1
  bool backwards = false;    // cos(angle) < 0
  bool no_progress = false;  // v*cos(angle) < min_progress_mps after more than grace_steps steps
  bool any() const { return off_track || backwards || no_progress; }
};

// Whether an episode terminates at `state`, reached after `steps` steps of the episode.
TorcsTermination torcsTermination(const torcs::ScrState& state, int steps, int no_progress_grace_steps,
                                  double min_progress_mps);

}  // namespace rcbc::envs
