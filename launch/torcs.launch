<!-- TORCS in console mode with rcbc's SCR robot, and the bridge to ROS:
     vehicle/state, /clock, tf odom -> base_link, /diagnostics; listens on vehicle/command.
       roslaunch rcbc torcs.launch track:=g-track-2 laps:=5 -->
<launch>
  <arg name="track" default="g-track-1" doc="TORCS track name (a directory under /usr/share/games/torcs/tracks/road/)"/>
  <arg name="track_category" default="road" doc="track category: road, oval or dirt"/>
  <arg name="laps" default="3" doc="race length in laps; the race (and TORCS) ends after them"/>
  <arg name="headless" default="true" doc="true: console mode, no display, faster than real time; false: TORCS window (needs DISPLAY)"/>
  <arg name="port" default="3001" doc="SCR UDP port (3001 + robot index); 0: any free port"/>
  <arg name="launch_torcs" default="true" doc="false: do not start TORCS, connect to the SCR server at host:port"/>
  <arg name="host" default="127.0.0.1" doc="SCR server address when launch_torcs is false"/>
  <arg name="real_time_factor" default="0.0" doc="cap on simulated/wall speed: 1 = real time (people driving), 0 = as fast as possible"/>
  <arg name="exit_at_race_end" default="false" doc="true: stop the bridge (and this launch) when the race ends"/>
  <arg name="wait_for_subscribers" default="0" doc="hold the race start until vehicle/state has this many subscribers"/>
  <arg name="sync_command_wait" default="" doc="s (wall): how long the bridge waits for the command answering each state; empty: config/torcs_bridge.yaml's (0.02)"/>
  <arg name="use_sim_time" default="true" doc="nodes follow the simulated /clock the bridge publishes"/>
  <arg name="respawn" default="true" doc="restart the bridge when it dies while roscore lives; ignored with exit_at_race_end (then the bridge is required). When roscore goes away the bridge brakes the car and exits with status 3: restart the whole launch (a new roscore has none of these parameters)"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <node pkg="rcbc" type="torcs_bridge_node" name="torcs_bridge" output="screen" required="$(arg exit_at_race_end)"
        respawn="$(eval respawn and not exit_at_race_end)" respawn_delay="1" clear_params="true">
    <rosparam command="load" file="$(find rcbc)/config/torcs_bridge.yaml"/>
    <param name="track" value="$(arg track)"/>
    <param name="track_category" value="$(arg track_category)"/>
    <param name="laps" value="$(arg laps)"/>
    <param name="headless" value="$(arg headless)"/>
    <param name="port" value="$(arg port)"/>
    <param name="launch_torcs" value="$(arg launch_torcs)"/>
    <param name="host" value="$(arg host)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="exit_at_race_end" value="$(arg exit_at_race_end)"/>
    <param name="wait_for_subscribers" value="$(arg wait_for_subscribers)"/>
    <param if="$(eval sync_command_wait != '')" name="sync_command_wait" type="double" value="$(arg sync_command_wait)"/>
  </node>
</launch>
