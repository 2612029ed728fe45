#include "rcbc/envs/torcs_reward.h"

#include <cmath>

namespace rcbc::envs {

double torcsReward(const torcs::ScrState& state, double previous_damage) {
  if (state.damage > previous_damage) return -1.0;  // as gym_torcs: replaces, does not add
  const double v = state.speed_x_mps;
  return v * std::cos(state.angle_rad) - std::fabs(v * std::sin(state.angle_rad)) -
         v * std::fabs(state.track_position);
}

TorcsTermination torcsTermination(const torcs::ScrState& state, int steps, int no_progress_grace_steps,
                                  double min_progress_mps) {
  const double c = std::cos(state.angle_rad);
  TorcsTermination t;
  t.off_track = std::fabs(state.track_position) > 1.0;
  t.backwards = c < 0.0;
  t.no_progress = steps > no_progress_grace_steps && state.speed_x_mps * c < min_progress_mps;
  return t;
}

}  // namespace rcbc::envs
