#include "rcbc/torcs/gearbox.h"

#include <algorithm>

#include "rcbc/torcs/scr_codec.h"

namespace rcbc::torcs {

int Gearbox::shiftPoint(int engaged_gear, double rpm) {
  // SimpleDriver (SCR championship C++ client): gearUp / gearDown, index gear - 1.
  static constexpr double kUp[6] = {5000, 6000, 6000, 6500, 7000, 0};
  static constexpr double kDown[6] = {0, 2500, 3000, 3000, 3500, 3500};
  if (engaged_gear < 1) return 1;
  const int g = std::min(engaged_gear, kMaxGear);
  if (g < kMaxGear && rpm >= kUp[g - 1]) return g + 1;
  if (g > 1 && rpm <= kDown[g - 1]) return g - 1;
  return g;
}

int Gearbox::gearFor(int engaged_gear, double rpm, std::uint64_t tick) {
  const int engaged = std::clamp(engaged_gear, kMinGear, kMaxGear);
  bool fresh = false;  // no shift of ours to wait for
  if (!has_gear_ || tick < last_shift_tick_) {
    has_gear_ = true;
    gear_ = engaged;
    last_shift_tick_ = tick;
    fresh = true;
  }
  if (fresh || tick - last_shift_tick_ >= kMinTicksBetweenShifts || gear_ < 1) {
    const int wanted = shiftPoint(engaged, rpm);
    if (wanted != gear_) {
      gear_ = wanted;
      last_shift_tick_ = tick;
    }
  }
  return gear_;
}

int Gearbox::gearFor(const ScrState& state, std::uint64_t fallback_tick) {
  return gearFor(state.gear, state.engine_rpm, state.has_tick ? state.tick : fallback_tick);
}

void Gearbox::reset() {
  has_gear_ = false;
  gear_ = 1;
  last_shift_tick_ = 0;
}

}  // namespace rcbc::torcs
