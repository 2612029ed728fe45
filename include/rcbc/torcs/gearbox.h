#pragma once
// Gearbox: the one automatic gearbox of rcbc's TORCS drivers, used by the training env
// (TorcsEnv) and the bridge (TorcsBridge, for commands with gear 0) alike, so a policy
// drives with the gears it was trained with.
//
// Shift points: those of the SCR championship's sample driver (SimpleDriver), in SCR rpm:
// up at 5000/6000/6000/6500/7000 from gears 1..5, down at 2500/3000/3000/3500/3500 from
// gears 2..6; from neutral or reverse, first. Hysteresis: at most one shift every
// kMinTicksBetweenShifts ticks (200 ms of simulated time): TORCS takes a while to engage a
// gear, and deciding again from the not-yet-engaged gear would shift twice.
#include <cstdint>

namespace rcbc::torcs {

struct ScrState;

class Gearbox {
 public:
  static constexpr int kMinGear = -1;
  static constexpr int kMaxGear = 6;
  static constexpr std::uint64_t kMinTicksBetweenShifts = 10;

  // The shift table alone: the gear to engage from `engaged_gear` at `rpm` (one step).
  static int shiftPoint(int engaged_gear, double rpm);

  // The gear to command at game tick `tick`, given the engaged gear and SCR rpm of the
  // state at that tick. The first call, and one with a tick lower than the last shift's (a
  // new race), starts afresh from the engaged gear and may shift at once.
  int gearFor(int engaged_gear, double rpm, std::uint64_t tick);
  // The same from a state; `fallback_tick` counts for servers that send no (tick N).
  int gearFor(const ScrState& state, std::uint64_t fallback_tick);
  // Forgets the race (call at every new race).
  void reset();

  int gear() const { return gear_; }

 private:
  bool has_gear_ = false;
  int gear_ = 1;
  std::uint64_t last_shift_tick_ = 0;
};

}  // namespace rcbc::torcs
