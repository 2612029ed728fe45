# Command to one car, on vehicle/command. torcs_bridge_node rejects any non-finite field and
# clamps the rest to the ranges below; a command older than ~command_timeout is ignored.
Header header        # stamp = time the command was computed
float64 steering     # -1 full right .. +1 full left (1 = 0.366519 rad at the wheels in TORCS)
float64 throttle     # 0..1
float64 brake        # 0..1
float64 clutch       # 0..1
int8 gear            # -1 reverse, 0 neutral, 1..6; 0 with automatic_gear = let the bridge choose
