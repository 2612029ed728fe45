<!-- Drive in TORCS with a trained checkpoint: the bridge (torcs.launch) and policy_node.
       roslaunch rcbc drive.launch policy:=$HOME/rcbc_runs/rcbc_torcs.ckpt [nodelet:=true]
       roslaunch rcbc drive.launch policy_library:="[$HOME/rcbc_runs/rcbc_best.ckpt, $HOME/rcbc_runs/rcbc_speed_best.ckpt]"
       rosservice call /policy/set_alpha 0.6     (alpha-conditioned checkpoint or a policy_library)
       rostopic echo /policy/status
     A checkpoint announced on /trainer/checkpoint (a trainer_node running alongside) is
     picked up at once; rosservice call /policy/reload reads the file in use again. -->
<launch>
  <arg name="policy" default="$(env HOME)/rcbc_runs/rcbc_torcs.ckpt" doc="checkpoint to drive with (trained on env torcs)"/>
  <arg name="policy_library" default="" doc="a YAML list of fixed-alpha checkpoints, e.g. [comfort.ckpt, speed.ckpt]: /policy/set_alpha picks the one with the nearest trained alpha (the first drives at the start); non-empty: the policy arg is not used"/>
  <arg name="alpha" default="-1" doc="initial alpha for an alpha-conditioned checkpoint; negative: the checkpoint's"/>
  <arg name="deterministic" default="true" doc="true: the policy's mean action; false: sample from it"/>
  <arg name="track" default="g-track-1" doc="TORCS track name"/>
  <arg name="laps" default="1" doc="race length in laps"/>
  <arg name="headless" default="true" doc="true: console mode, no display; false: TORCS window (needs DISPLAY)"/>
  <arg name="port" default="3001" doc="SCR UDP port; 0: any free port"/>
  <arg name="real_time_factor" default="1.0" doc="cap on simulated/wall speed: 1 = real time (to watch), 0 = as fast as possible"/>
  <arg name="sync_command_wait" default="1.0" doc="s (wall): how long the bridge waits for the policy's answer to each state; long enough that a busy machine does not make the policy act a tick late, so the drive does not depend on the load (late answers are counted on /diagnostics)"/>
  <arg name="exit_at_race_end" default="true" doc="true: end the launch when the race ends"/>
  <arg name="respawn" default="true" doc="restart policy_node (and the bridge, unless exit_at_race_end) when it dies while roscore lives; after roscore itself went away (exit status 3) restart the whole launch"/>

  <arg name="nodelet" default="false" doc="true: the bridge and the policy as nodelets in one manager (driving_manager): a state reaches the policy without a socket"/>
  <arg name="wait_for_subscribers" default="1" doc="hold the race start until vehicle/state has this many subscribers (the policy; more when something else records)"/>

  <group unless="$(arg nodelet)">
    <include file="$(find rcbc)/launch/torcs.launch">
      <arg name="track" value="$(arg track)"/>
      <arg name="laps" value="$(arg laps)"/>
      <arg name="headless" value="$(arg headless)"/>
      <arg name="port" value="$(arg port)"/>
      <arg name="real_time_factor" value="$(arg real_time_factor)"/>
      <arg name="sync_command_wait" value="$(arg sync_command_wait)"/>
      <arg name="exit_at_race_end" value="$(arg exit_at_race_end)"/>
      <arg name="wait_for_subscribers" value="$(arg wait_for_subscribers)"/>  <!-- the race starts once the policy listens -->
      <arg name="respawn" value="$(arg respawn)"/>
    </include>

    <!-- Respawned, not required: while it is gone the bridge's watchdog brakes the car, and a
         restarted policy_node picks up driving (a bad checkpoint makes it exit again, once a second). -->
    <node pkg="rcbc" type="policy_node" name="policy" output="screen" respawn="$(arg respawn)" respawn_delay="1"
          clear_params="true">
      <rosparam command="load" file="$(find rcbc)/config/policy.yaml"/>
      <param name="package_dir" value="$(find rcbc)"/>
      <param unless="$(eval policy_library != '')" name="policy" value="$(arg policy)"/>
      <rosparam if="$(eval policy_library != '')" param="policy_library" subst_value="true">$(arg policy_library)</rosparam>
      <param name="alpha" type="double" value="$(arg alpha)"/>
      <param name="deterministic" value="$(arg deterministic)"/>
    </node>
  </group>

  <!-- The same nodes as nodelets (src/nodelets/driving_nodelets.cpp), same names, parameters and
       topics. The manager is required: if it dies, the launch ends (respawn is for the nodes). -->
  <group if="$(arg nodelet)">
    <param name="/use_sim_time" value="true"/>
    <node pkg="nodelet" type="nodelet" name="driving_manager" args="manager" output="screen" required="true"/>
    <node pkg="nodelet" type="nodelet" name="torcs_bridge" args="load rcbc/TorcsBridgeNodelet driving_manager"
          output="screen" clear_params="true">
      <rosparam command="load" file="$(find rcbc)/config/torcs_bridge.yaml"/>
      <param name="track" value="$(arg track)"/>
      <param name="laps" value="$(arg laps)"/>
      <param name="headless" value="$(arg headless)"/>
      <param name="port" value="$(arg port)"/>
      <param name="real_time_factor" value="$(arg real_time_factor)"/>
      <param name="sync_command_wait" type="double" value="$(arg sync_command_wait)"/>
      <!-- The policy answers within ~30 us in this process: poll 100 us for it before blocking
           (a blocked thread's wake-up costs ~25 us; policy_latency measures both). -->
      <param name="answer_spin" type="double" value="0.0001"/>
      <param name="exit_at_race_end" value="$(arg exit_at_race_end)"/>
      <param name="wait_for_subscribers" value="$(arg wait_for_subscribers)"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="policy" args="load rcbc/PolicyNodelet driving_manager" output="screen"
          clear_params="true">
      <rosparam command="load" file="$(find rcbc)/config/policy.yaml"/>
      <param name="package_dir" value="$(find rcbc)"/>
      <param unless="$(eval policy_library != '')" name="policy" value="$(arg policy)"/>
      <rosparam if="$(eval policy_library != '')" param="policy_library" subst_value="true">$(arg policy_library)</rosparam>
      <param name="alpha" type="double" value="$(arg alpha)"/>
      <param name="deterministic" value="$(arg deterministic)"/>
    </node>
  </group>
</launch>
