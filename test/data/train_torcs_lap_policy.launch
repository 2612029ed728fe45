<!-- Regenerates test/data/torcs_lap_policy.ckpt (see README.md here):
       roslaunch rcbc train_torcs_lap_policy.launch output:=/tmp/lap_policy
       cp /tmp/lap_policy/torcs_lap_policy.ckpt test/data/ -->
<launch>
  <arg name="output" default="/tmp/rcbc_torcs_lap_policy" doc="directory for the checkpoint and the CSV log"/>
  <arg name="demonstrations" default="bags/torcs_expert_demo.bag" doc="demonstration bag (relative to the package or absolute)"/>
  <node pkg="rcbc" type="trainer_node" name="trainer" output="screen" required="true" clear_params="true">
    <rosparam command="load" file="$(find rcbc)/test/data/torcs_lap_policy_train.yaml"/>
    <param name="package_dir" value="$(find rcbc)"/>
    <param name="checkpoint_dir" value="$(arg output)"/>
    <param name="log_dir" value="$(arg output)"/>
    <param name="demonstrations" type="str" value="$(arg demonstrations)"/>
  </node>
</launch>
