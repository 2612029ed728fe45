<!-- Record demonstrations: TORCS + bridge, a driver (the scripted expert or a person at the
     keyboard) and rosbag record of vehicle/state and vehicle/command into one bag.
       roslaunch rcbc record_demo.launch bag:=/tmp/expert.bag laps:=3
       roslaunch rcbc record_demo.launch driver:=teleop bag:=/tmp/me.bag   (drive in this terminal)
     The launch ends by itself when the race is over (or after `duration`). -->
<launch>
  <arg name="driver" default="expert" doc="who drives: expert (expert_driver_node) or teleop (keyboard_teleop_node in this terminal)"/>
  <arg name="bag" default="$(env HOME)/torcs_demo.bag" doc="output bag (absolute path); overwritten"/>
  <arg name="laps" default="3" doc="race length in laps; recording stops when the race ends"/>
  <arg name="duration" default="0" doc="also stop after this many seconds of simulated time (0: at the race end only)"/>
  <arg name="track" default="g-track-1" doc="TORCS track name"/>
  <arg name="port" default="3001" doc="SCR UDP port; 0: any free port"/>
  <arg name="headless" default="true" doc="console mode (no display)"/>
  <arg name="compression" default="lz4" doc="bag compression: none, lz4 or bz2"/>
  <arg name="stop_at_end" default="true" doc="end the whole launch when the race or the recording ends (tests set false)"/>
  <arg name="real_time_factor" default="$(eval 1.0 if driver == 'teleop' else 10.0)"
       doc="simulated/wall speed cap: 1 (real time) for teleop; 10 for the expert, a rate rosbag record keeps up with (it drops states beyond a few thousand per second)"/>

  <include file="$(find rcbc)/launch/torcs.launch">
    <arg name="track" value="$(arg track)"/>
    <arg name="laps" value="$(arg laps)"/>
    <arg name="port" value="$(arg port)"/>
    <arg name="headless" value="$(arg headless)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="exit_at_race_end" value="$(arg stop_at_end)"/>
    <!-- the recorder, and the expert: the race starts once they listen -->
    <arg name="wait_for_subscribers" value="$(eval 2 if driver == 'expert' else 1)"/>
  </include>

  <!-- The expert is stateless: respawned when it dies while roscore lives. The teleop is not
       (q quits it on purpose). -->
  <node if="$(eval driver == 'expert')" pkg="rcbc" type="expert_driver_node" name="expert_driver" output="screen"
        respawn="true" respawn_delay="1" clear_params="true">
    <rosparam command="load" file="$(find rcbc)/config/expert_driver.yaml"/>
  </node>
  <node if="$(eval driver == 'teleop')" pkg="rcbc" type="keyboard_teleop_node" name="keyboard_teleop" output="screen" clear_params="true"/>
  <node unless="$(eval driver in ('expert', 'teleop'))" pkg="rcbc" type="driver_arg_must_be_expert_or_teleop" name="bad_driver_arg"/>

  <arg name="compression_flag" value="$(eval '' if compression == 'none' else '--' + compression)"/>
  <arg name="duration_flag" value="$(eval '--duration=' + str(duration) if float(duration) > 0 else '')"/>
  <node pkg="rosbag" type="record" name="demo_recorder" output="screen" required="$(arg stop_at_end)"
        args="-O $(arg bag) $(arg compression_flag) $(arg duration_flag) vehicle/state vehicle/command"/>
</launch>
