<!-- rollout_worker_node processes INDEX .. INDEX + COUNT - 1 for the trainer NAME, on MACHINE
     (a <machine> declared by the including file). Included by train_distributed.launch, once per
     host; it includes itself for the next index. Each worker loads the trainer's config (its env
     and env_options); env torcs: worker k starts its own TORCS on port PORT + k - INDEX. -->
<launch>
  <arg name="config" doc="trainer configuration: config/train_CONFIG.yaml (the worker uses its env and env_options)"/>
  <arg name="trainer" default="trainer" doc="the trainer node's name"/>
  <arg name="machine" doc="the machine (declared with machine tags) the workers run on"/>
  <arg name="index" default="0" doc="the first worker's ~index"/>
  <arg name="count" default="1" doc="how many workers to start from index on"/>
  <arg name="port" default="3101" doc="env torcs: the first worker's TORCS port (the next worker uses port + 1)"/>
  <arg name="batch_steps" default="1024" doc="steps per RolloutBatch message"/>
  <arg name="respawn" default="true" doc="restart a worker that dies (it joins again and is used from the next iteration)"/>

  <node if="$(eval int(count) > 0)" pkg="rcbc" type="rollout_worker_node" name="rollout_worker_$(arg index)"
        machine="$(arg machine)" output="screen" respawn="$(arg respawn)" respawn_delay="1" clear_params="true">
    <rosparam command="load" file="$(find rcbc)/config/train_$(arg config).yaml"/>
    <param name="package_dir" value="$(find rcbc)"/>
    <param name="index" type="int" value="$(arg index)"/>
    <param name="trainer_name" value="$(arg trainer)"/>
    <param name="batch_steps" type="int" value="$(arg batch_steps)"/>
    <param if="$(eval config == 'torcs')" name="env_options/port" type="int" value="$(arg port)"/>
  </node>
  <include if="$(eval int(count) > 1)" file="$(find rcbc)/launch/rollout_workers.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="trainer" value="$(arg trainer)"/>
    <arg name="machine" value="$(arg machine)"/>
    <arg name="index" value="$(eval int(index) + 1)"/>
    <arg name="count" value="$(eval int(count) - 1)"/>
    <arg name="port" value="$(eval int(port) + 1)"/>
    <arg name="batch_steps" value="$(arg batch_steps)"/>
    <arg name="respawn" value="$(arg respawn)"/>
  </include>
</launch>
