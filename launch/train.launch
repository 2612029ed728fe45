<!-- Train RCBC (or a baseline) with trainer_node from demonstration bags.
       roslaunch rcbc train.launch                                  (TORCS, config/train_torcs.yaml: RCBC from
                                                                     bags/torcs_expert_demo.bag on g-track-1)
       roslaunch rcbc train.launch algorithm:=ppo name:=trainer_ppo port:=3151   (a baseline alongside)
       roslaunch rcbc train.launch config:=gridworld                (Grid-World, config/train_gridworld.yaml)
       roslaunch rcbc train.launch config:=inverted_pendulum alpha:=0.9 iterations:=20
       roslaunch rcbc train.launch alpha_samples:="[0.2, 0.4, 0.6, 0.8, 1.0]" run_name:=rcbc_conditioned
                                                                    (one alpha-conditioned policy for every alpha)
       rosservice call /trainer/set_alpha 0.5                       (while it trains)
       rostopic echo /trainer/status
     Ctrl-C finishes the iteration, saves a checkpoint and exits. -->
<launch>
  <arg name="config" default="torcs" doc="trainer configuration: config/train_CONFIG.yaml (torcs, gridworld, inverted_pendulum, inverted_double_pendulum)"/>
  <arg name="name" default="trainer" doc="node name (services and topics under /NAME/); give each trainer running at the same time its own"/>
  <arg name="port" default="" doc="env torcs: UDP port of the TORCS the env starts (each concurrent trainer needs its own); empty: the config's env_options/port"/>
  <arg name="track" default="" doc="env torcs: TORCS track; empty: the config's env_options/track (g-track-1)"/>
  <arg name="algorithm" default="" doc="ppo, ppo_rs, ppo_gail, rcbc or constrain2; empty: the config's"/>
  <arg name="alpha" default="" doc="reward threshold ratio alpha (threshold = alpha x R_max); empty: the config's trainer/rcbc/alpha"/>
  <arg name="iterations" default="" doc="training iterations (0: until Ctrl-C); empty: the config's"/>
  <arg name="seed" default="" doc="random seed; empty: the config's trainer/seed"/>
  <arg name="demonstrations" default="" doc="demonstration bag path or glob (relative to the package or absolute), or a YAML list of them such as [a.bag, b.bag]; empty: the config's list"/>
  <arg name="state_topic" default="" doc="env torcs: topic of the vehicle states in the bags; empty: the config's (vehicle/state)"/>
  <arg name="command_topic" default="" doc="env torcs: topic of the vehicle commands in the bags; empty: the config's (vehicle/command)"/>
  <arg name="pairing_clock" default="" doc="env torcs: header (pair states and commands by their stamps) or receive (by the time the bag received them, for a bag recorded on mixed clocks; less exact); empty: the config's (header)"/>
  <arg name="output" default="$(env HOME)/rcbc_runs" doc="directory for checkpoints and the CSV log"/>
  <arg name="run_name" default="" doc="file name stem of checkpoints and log; empty: algorithm_env"/>
  <arg name="checkpoint_every" default="" doc="iterations between checkpoints (0: only at the end); empty: the config's"/>
  <arg name="init_checkpoint" default="" doc="start from this checkpoint: model correction (Eq. 7) or resume, see init_mode"/>
  <arg name="init_mode" default="correct" doc="with init_checkpoint: correct (RCBC model correction, threshold alpha x Q_old), resume (continue that run) or start (this run's algorithm and threshold from that network, e.g. RCBC from a PPO policy)"/>
  <arg name="alpha_min" default="" doc="smallest alpha ~set_alpha accepts; empty: the config's"/>
  <arg name="alpha_max" default="" doc="largest alpha ~set_alpha accepts; empty: the config's"/>
  <arg name="eval_every" default="" doc="iterations between deterministic evaluations; the best evaluated checkpoint is kept as RUN_best.ckpt (0: none); empty: the config's"/>
  <arg name="params" default="" doc="a YAML file of trainer_node private parameters loaded over the config (e.g. trainer: {rcbc: {r_base: 129000}}); empty: none"/>
  <arg name="num_workers" default="" doc="envs the trainer collects with in its own process, one thread each (env torcs: each its own TORCS on port, port + 1, ...); empty: the config's (1)"/>
  <arg name="remote_workers" default="" doc="rollout_worker_node processes (on this or other hosts) that collect slices after the trainer's own envs; see train_distributed.launch; empty: the config's (0)"/>
  <arg name="worker_timeout" default="" doc="with remote_workers: seconds after the policy broadcast by which a worker's slice must be complete, else the trainer's own envs collect it; empty: the config's (60)"/>
  <arg name="alpha_samples" default="" doc="alpha-conditioned RCBC: a YAML list of alphas, e.g. [0.2, 0.4, 0.6, 0.8, 1.0]; each episode draws one, the policy takes it as an input, each has its own multiplier against alpha x R_max (sets trainer/rcbc/alpha_samples and trainer/policy/alpha_conditioned true); empty: one fixed alpha"/>

  <!-- clear_params: this launch's configuration only; nothing an earlier launch on the same roscore
       set (a TORCS env_options/max_laps, an init_checkpoint, alpha_samples) carries over. -->
  <node pkg="rcbc" type="trainer_node" name="$(arg name)" output="screen" required="true" clear_params="true">
    <rosparam command="load" file="$(find rcbc)/config/train_$(arg config).yaml"/>
    <rosparam if="$(eval params != '')" command="load" file="$(arg params)"/>
    <param name="package_dir" value="$(find rcbc)"/>
    <param name="checkpoint_dir" value="$(arg output)"/>
    <param name="log_dir" value="$(arg output)"/>
    <param name="init_mode" value="$(arg init_mode)"/>
    <param if="$(eval init_checkpoint != '')" name="init_checkpoint" value="$(arg init_checkpoint)"/>
    <param if="$(eval algorithm != '')" name="algorithm" value="$(arg algorithm)"/>
    <param if="$(eval alpha != '')" name="trainer/rcbc/alpha" type="double" value="$(arg alpha)"/>
    <param if="$(eval iterations != '')" name="iterations" type="int" value="$(arg iterations)"/>
    <param if="$(eval seed != '')" name="trainer/seed" type="int" value="$(arg seed)"/>
    <param if="$(eval demonstrations != '' and not demonstrations.lstrip().startswith('['))" name="demonstrations" type="str" value="$(arg demonstrations)"/>
    <rosparam if="$(eval demonstrations.lstrip().startswith('['))" param="demonstrations" subst_value="true">$(arg demonstrations)</rosparam>
    <param if="$(eval state_topic != '')" name="state_topic" type="str" value="$(arg state_topic)"/>
    <param if="$(eval command_topic != '')" name="command_topic" type="str" value="$(arg command_topic)"/>
    <param if="$(eval pairing_clock != '')" name="pairing_clock" type="str" value="$(arg pairing_clock)"/>
    <param if="$(eval run_name != '')" name="run_name" value="$(arg run_name)"/>
    <param if="$(eval eval_every != '')" name="eval_every" type="int" value="$(arg eval_every)"/>
    <param if="$(eval checkpoint_every != '')" name="checkpoint_every" type="int" value="$(arg checkpoint_every)"/>
    <param if="$(eval alpha_min != '')" name="alpha_min" type="double" value="$(arg alpha_min)"/>
    <param if="$(eval alpha_max != '')" name="alpha_max" type="double" value="$(arg alpha_max)"/>
    <param if="$(eval port != '')" name="env_options/port" type="int" value="$(arg port)"/>
    <param if="$(eval track != '')" name="env_options/track" type="str" value="$(arg track)"/>
    <param if="$(eval num_workers != '')" name="num_workers" type="int" value="$(arg num_workers)"/>
    <param if="$(eval remote_workers != '')" name="remote_workers" type="int" value="$(arg remote_workers)"/>
    <param if="$(eval worker_timeout != '')" name="worker_timeout" type="double" value="$(arg worker_timeout)"/>
    <rosparam if="$(eval alpha_samples != '')" param="trainer/rcbc/alpha_samples" subst_value="true">$(arg alpha_samples)</rosparam>
    <param if="$(eval alpha_samples != '')" name="trainer/policy/alpha_conditioned" type="bool" value="true"/>
  </node>
</launch>
