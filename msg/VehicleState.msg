# State of one car, in SI units (REP-103), as published by torcs_bridge_node on vehicle/state.
# SCR's km/h and its conventions are converted in one place (rcbc/torcs/scr_codec.h).
Header header                 # stamp = simulated time of the tick; frame_id = "base_link"
uint64 tick                   # simulation tick counter (20 ms of simulated time per tick)
float64 angle                 # rad, angle between the track axis and the car heading
float64 track_position        # -1 right edge .. 0 axis .. +1 left edge (|x| > 1: off track)
float64 speed_x               # m/s, along the car's longitudinal axis
float64 speed_y               # m/s, lateral
float64 speed_z               # m/s, vertical
float64[] track_edges         # m, range finders (one per configured angle, up to 200; -1 off track)
float64[] wheel_spin          # rad/s, front-left, front-right, rear-left, rear-right
float64 rpm                   # engine revolutions per minute
int8 gear                     # -1 reverse, 0 neutral, 1..6
float64 distance_raced        # m since the start of the race
float64 distance_from_start   # m along the track from the start line
float64 damage                # TORCS damage points (0 = none)
float64 current_lap_time      # s
float64 last_lap_time         # s (0 before the first lap is complete)
bool has_pose                 # true when x, y, yaw below are known
float64 x                     # m, world frame ("odom")
float64 y                     # m
float64 yaw                   # rad
