<!-- One recorded drive for the driving report (scripts/demo): TORCS + bridge, a driver (a
     trained checkpoint through policy_node, or expert_driver_node) and rosbag record of
     vehicle/state, vehicle/command and vehicle/applied_command. The race starts once the
     driver and the recorder listen (the bag starts at tick 1); the launch ends with the race.
       roslaunch rcbc drive_record.launch driver:=policy policy:=$HOME/rcbc_runs/rcbc_torcs.ckpt bag:=/tmp/rcbc.bag
       roslaunch rcbc drive_record.launch driver:=expert bag:=/tmp/expert.bag
       roslaunch rcbc drive_record.launch policy:=$HOME/rcbc_runs/rcbc_conditioned.ckpt alpha:=0.4 bag:=/tmp/a0.4.bag
       roslaunch rcbc drive_record.launch driver:=expert expert_config:=$PWD/config/expert_driver_fast.yaml laps:=3 real_time_factor:=5 bag:=/tmp/demo.bag
       rosbag compress -j /tmp/demo.bag; cp /tmp/demo.bag bags/torcs_expert_demo.bag   (the shipped demonstration; at 5x no message is dropped)
       then rcbc_drive_report reads the bags (scripts/demo) -->
<launch>
  <arg name="driver" default="policy" doc="who drives: policy (policy_node with the checkpoint `policy`) or expert (expert_driver_node)"/>
  <arg name="policy" default="$(env HOME)/rcbc_runs/rcbc_torcs.ckpt" doc="checkpoint to drive with when driver is policy (trained on env torcs)"/>
  <arg name="alpha" default="" doc="policy_node ~alpha: the alpha an alpha-conditioned checkpoint drives at; empty: the checkpoint's trained alpha (a fixed-alpha checkpoint accepts only its own)"/>
  <arg name="expert_config" default="$(find rcbc)/config/expert_driver.yaml" doc="expert_driver_node parameters when driver is expert"/>
  <arg name="bag" default="$(env HOME)/rcbc_drive.bag" doc="output bag (absolute path); overwritten"/>
  <arg name="laps" default="1" doc="race length in laps; the launch ends with the race"/>
  <arg name="duration" default="0" doc="also stop after this many seconds of simulated time (0: at the race end only; a car that left the track never ends its race)"/>
  <arg name="track" default="g-track-1" doc="TORCS track name"/>
  <arg name="port" default="3001" doc="SCR UDP port; 0: any free port"/>
  <arg name="sync_command_wait" default="0.2" doc="s (wall): how long the bridge waits for the answer to each state; longer than the bridge's default so a loaded machine does not make the driver act a tick late (the drive then does not depend on the load)"/>
  <arg name="compression" default="none" doc="bag compression: none, lz4 or bz2"/>
  <arg name="real_time_factor" default="10.0" doc="simulated/wall speed cap; 10 is a rate rosbag record keeps up with (it drops states beyond a few thousand per second)"/>

  <include file="$(find rcbc)/launch/torcs.launch">
    <arg name="track" value="$(arg track)"/>
    <arg name="laps" value="$(arg laps)"/>
    <arg name="port" value="$(arg port)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="exit_at_race_end" value="true"/>
    <arg name="wait_for_subscribers" value="2"/>  <!-- the driver and the recorder -->
    <arg name="sync_command_wait" value="$(arg sync_command_wait)"/>
  </include>

  <!-- clear_params: an ~alpha left on the parameter server by an earlier drive (alpha:=...) must not reach
       the next one under the same roscore -->
  <node if="$(eval driver == 'policy')" pkg="rcbc" type="policy_node" name="policy" output="screen" required="true"
        clear_params="true">
    <rosparam command="load" file="$(find rcbc)/config/policy.yaml"/>
    <param name="package_dir" value="$(find rcbc)"/>
    <param name="policy" value="$(arg policy)"/>
    <param name="checkpoint_topic" value=""/>  <!-- drive this checkpoint only -->
    <param if="$(eval alpha != '')" name="alpha" type="double" value="$(arg alpha)"/>
  </node>
  <node if="$(eval driver == 'expert')" pkg="rcbc" type="expert_driver_node" name="expert_driver" output="screen" clear_params="true">
    <rosparam command="load" file="$(arg expert_config)"/>
  </node>
  <node unless="$(eval driver in ('policy', 'expert'))" pkg="rcbc" type="driver_arg_must_be_policy_or_expert" name="bad_driver_arg"/>

  <arg name="compression_flag" value="$(eval '' if compression == 'none' else '--' + compression)"/>
  <arg name="duration_flag" value="$(eval '--duration=' + str(duration) if float(duration) > 0 else '')"/>
  <node pkg="rosbag" type="record" name="drive_recorder" output="screen" required="true"
        args="-O $(arg bag) $(arg compression_flag) $(arg duration_flag) vehicle/state vehicle/command vehicle/applied_command"/>
</launch>
