# expert_driver_node private parameters: the smooth, moderate "human-like" demonstrator
# (paper, section 4.3). README: "Expert driver".
target_speed: 19.44            # m/s (70 km/h): cruise speed, deliberately below the car's best
min_corner_speed: 11.0         # m/s: slowest speed the bend rule asks for
corner_speed_per_metre: 0.25   # desired speed = this x free distance ahead (m), within [min_corner_speed, target_speed]
heading_gain: 1.0              # rad of wheel angle per rad of heading error
position_gain: 0.35            # rad of wheel angle per unit of track_position
steering_time_constant: 0.2    # s: first-order low-pass on the steering command
max_steering_rate: 2.0         # full locks per second
speed_gain: 0.25               # throttle per m/s of speed error
cruise_throttle: 0.012         # feed-forward throttle per m/s of desired speed
brake_gain: 0.08               # brake per m/s above the desired speed (beyond the deadband)
brake_deadband: 1.0            # m/s above the desired speed before braking
pedal_time_constant: 0.15      # s: low-pass on throttle and brake
