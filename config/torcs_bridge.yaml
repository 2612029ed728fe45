# torcs_bridge_node private parameters (README: "TORCS bridge"). Launch args override the
# TORCS ones (track, laps, headless, port).
launch_torcs: true        # start TORCS (console mode) here; false: connect to host:port
track: g-track-1          # TORCS track (a directory under /usr/share/games/torcs/tracks/<category>/)
track_category: road      # road, oval or dirt
laps: 3                   # race length; the server ends the race (***shutdown***) after it
headless: true            # console mode: no display, runs far faster than real time
host: 127.0.0.1           # SCR server when launch_torcs is false
port: 3001                # SCR UDP port (3001 + robot index); 0 with launch_torcs: any free port
synchronous: true         # the server waits for every action (our rcbc_scr default)
handshake_timeout: 10.0   # s (wall): give up identifying after this long, then retry
receive_timeout: 1.0      # s (wall): no state this long counts as a lost link
sync_command_wait: 0.02   # s (wall): synchronous mode waits this long for the command answering each state
answer_spin: 0.0          # s (wall): poll for the answer this long before blocking (drive.launch nodelet:=true: 0.0001)
real_time_factor: 0.0     # cap on simulated/wall speed (1 = real time, for people); 0 = as fast as possible
command_timeout: 0.2      # s (simulated): an older command is ignored and the car brakes
timeout_brake: 1.0        # brake the watchdog applies (0..1)
automatic_gear: true      # a command with gear 0 lets the bridge shift (SCR SimpleDriver shift points)
publish_clock: true       # /clock from simulated time (tick x 20 ms)
publish_tf: true          # odom -> base_link from the car pose
odom_frame: odom
base_frame: base_link
diagnostic_period: 1.0    # s (wall) between /diagnostics reports
exit_at_race_end: false   # shut the node down at ***shutdown*** (else relaunch or reconnect)
wait_for_subscribers: 0   # hold the race start until vehicle/state has this many subscribers (recorders, drivers)
subscriber_wait_timeout: 30.0  # s (wall): then start anyway, with a warning
