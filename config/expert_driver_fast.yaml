# expert_driver_node parameters of the shipped demonstration bags/torcs_expert_demo.bag: the
# "still high speed but more stable" demonstrator of the paper's section 4.3. Same control law as
# config/expert_driver.yaml (smooth, low-passed, rate-limited steering), faster speed schedule:
# 34.4 m/s average, lap 59.9 s from the grid on g-track-1, max |track_position| 0.40, no damage,
# mean |delta steering| 0.0039 per tick (PPO: 39 m/s, 0.050). The faster settings tried are in
# README (driving reproduction); 32 m/s corners left the track.
target_speed: 70.0             # m/s: never reached; the bend rule sets the pace
min_corner_speed: 28.0         # m/s: slowest speed the bend rule asks for
corner_speed_per_metre: 0.6    # desired speed = this x free distance ahead (m), within [min_corner_speed, target_speed]
heading_gain: 1.0              # rad of wheel angle per rad of heading error
position_gain: 0.35            # rad of wheel angle per unit of track_position
steering_time_constant: 0.2    # s: first-order low-pass on the steering command
max_steering_rate: 2.0         # full locks per second
speed_gain: 0.25               # throttle per m/s of speed error
cruise_throttle: 0.012         # feed-forward throttle per m/s of desired speed
brake_gain: 0.3                # brake per m/s above the desired speed (beyond the deadband)
brake_deadband: 1.0            # m/s above the desired speed before braking
pedal_time_constant: 0.15      # s: low-pass on throttle and brake
