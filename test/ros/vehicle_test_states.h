#pragma once
// A plausible vehicle/state for tests that write or publish drives: tick k + 1 of a car going
// straight along the track axis at `speed` m/s, with the sensor counts TorcsEnv needs (19 range
// finders, 4 wheels), stamped in simulated time as the bridge stamps it (20 ms per tick).
#include <rcbc/VehicleState.h>

inline rcbc::VehicleState straightDriveState(int k, double speed) {
  rcbc::VehicleState s;
  s.header.stamp = ros::Time(0.02 * (k + 1));
  s.header.frame_id = "base_link";
  s.tick = k + 1;
  s.speed_x = speed;
  s.track_edges.assign(19, 50.0);
  s.wheel_spin.assign(4, 30.0);
  s.rpm = 4000;
  s.gear = 2;
  s.distance_raced = s.distance_from_start = 0.02 * speed * k;
  return s;
}
