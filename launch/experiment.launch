<!-- A paper-reproduction experiment (rcbc_experiment) from a YAML file:
       roslaunch rcbc experiment.launch                                   (Grid-World, Figure 2)
       roslaunch rcbc experiment.launch name:=inverted_pendulum
     then scripts/plot_results OUTPUT draws the figures (its check option tests the findings). -->
<launch>
  <arg name="name" default="gridworld"
       doc="experiment in config/experiments/NAME.yaml: gridworld, inverted_pendulum, inverted_double_pendulum"/>
  <arg name="config" default="$(find rcbc)/config/experiments/$(arg name).yaml"
       doc="experiment YAML (overrides name); relative paths in it are taken from the package directory"/>
  <arg name="output" default="$(env HOME)/rcbc_results/$(arg name)"
       doc="directory for runs/*.csv, checkpoints and summary.csv"/>
  <arg name="extra" default="" doc="more rcbc_experiment options, e.g. seeds and iterations, see rcbc_experiment usage"/>
  <node pkg="rcbc" type="rcbc_experiment" name="experiment" output="screen" required="true"
        args="$(arg config) --output $(arg output) $(arg extra)"/>
</launch>
