<!-- trainer_node with rollout workers on other hosts (or, by default, on this one).
       roslaunch rcbc train_distributed.launch remote_workers:=2                  (all on this host)
       roslaunch rcbc train_distributed.launch config:=inverted_pendulum remote_workers:=4 num_workers:=2
     On several hosts (the package built and installed on every one; see the README):
       export ROS_MASTER_URI=http://trainer-host:11311 ROS_IP=<this host's address>   (on every host)
       roslaunch rcbc train_distributed.launch worker_host:=gpu-box-2 env_loader:=/path/to/ws/devel/env.sh \
           remote_workers:=16
     roslaunch starts the workers over ssh (the host must be in known_hosts, key login) with
     env_loader, a script that sets up the ROS environment and then runs its arguments. More hosts:
     copy the machine tag and the rollout_workers.launch include, each host with its own index range.
     With the worker count fixed (num_workers + remote_workers), a run is bit-identical on one
     machine to train.launch num_workers:=<the same total>. -->
<launch>
  <arg name="config" default="torcs" doc="trainer configuration: config/train_CONFIG.yaml, for the trainer and every worker"/>
  <arg name="name" default="trainer" doc="trainer node name (its topics and services under /NAME/)"/>
  <arg name="num_workers" default="1" doc="envs in the trainer's own process (slots 0 .. num_workers - 1)"/>
  <arg name="remote_workers" default="2" doc="rollout_worker_node processes (slots num_workers .. num_workers + remote_workers - 1)"/>
  <arg name="worker_timeout" default="60" doc="seconds after the policy broadcast by which a worker's slice must be complete; else the trainer's envs collect it and the worker must join again"/>
  <arg name="port" default="3001" doc="env torcs: the trainer's TORCS port (its envs use port .. port + num_workers - 1; worker k port + num_workers + k on its host)"/>
  <arg name="iterations" default="" doc="training iterations (0: until Ctrl-C); empty: the config's"/>
  <arg name="seed" default="" doc="random seed; empty: the config's trainer/seed"/>
  <arg name="algorithm" default="" doc="ppo, rcbc or constrain2 (ppo_rs, alpha_samples and model correction need local workers); empty: the config's"/>
  <arg name="alpha" default="" doc="reward threshold ratio alpha; empty: the config's"/>
  <arg name="output" default="$(env HOME)/rcbc_runs" doc="directory for checkpoints and the CSV log (on the trainer's host)"/>
  <arg name="run_name" default="" doc="file name stem of checkpoints and log; empty: algorithm_env"/>
  <arg name="checkpoint_every" default="" doc="iterations between checkpoints (0: only at the end); empty: the config's"/>
  <arg name="trainer_host" default="localhost" doc="host the trainer runs on"/>
  <arg name="worker_host" default="localhost" doc="host the rollout workers run on"/>
  <arg name="env_loader" default="$(optenv RCBC_ENV_LOADER /usr/bin/env)" doc="remote hosts: script that sets up the ROS environment (e.g. WORKSPACE/devel/env.sh) and runs its arguments"/>
  <arg name="ssh_user" default="$(optenv USER root)" doc="remote hosts: ssh user"/>
  <arg name="batch_steps" default="1024" doc="steps per RolloutBatch message"/>
  <arg name="respawn_workers" default="true" doc="restart a worker that dies (it joins again and is used from the next iteration)"/>

  <machine name="trainer_host" address="$(arg trainer_host)" env-loader="$(arg env_loader)" user="$(arg ssh_user)" default="true"/>
  <machine name="worker_host" address="$(arg worker_host)" env-loader="$(arg env_loader)" user="$(arg ssh_user)" default="never"/>

  <include file="$(find rcbc)/launch/train.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="name" value="$(arg name)"/>
    <arg name="port" value="$(eval arg('port') if config == 'torcs' else '')"/>
    <arg name="num_workers" value="$(arg num_workers)"/>
    <arg name="remote_workers" value="$(arg remote_workers)"/>
    <arg name="worker_timeout" value="$(arg worker_timeout)"/>
    <arg name="iterations" value="$(arg iterations)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="algorithm" value="$(arg algorithm)"/>
    <arg name="alpha" value="$(arg alpha)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="run_name" value="$(arg run_name)"/>
    <arg name="checkpoint_every" value="$(arg checkpoint_every)"/>
  </include>
  <include file="$(find rcbc)/launch/rollout_workers.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="trainer" value="$(arg name)"/>
    <arg name="machine" value="worker_host"/>
    <arg name="index" value="0"/>
    <arg name="count" value="$(arg remote_workers)"/>
    <arg name="port" value="$(eval int(port) + int(num_workers))"/>
    <arg name="batch_steps" value="$(arg batch_steps)"/>
    <arg name="respawn" value="$(arg respawn_workers)"/>
  </include>
</launch>
