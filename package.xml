<?xml version="1.0"?>
<package format="2">
  <name>rcbc</name>
  <version>0.1.0</version>
  <description>
    Reward-Constrained Behavior Cloning (RCBC) for vehicle control: learn to drive the way
    demonstrations drive while guaranteeing a lower bound on task reward. A ROS-free
    learning core (Eigen, MuJoCo) plus a ROS 1 layer: trainer, policy and TORCS bridge nodes.
  </description>
  <maintainer email="rcbc-maintainers@example.com">rcbc maintainers</maintainer>
  <license>BSD-3-Clause</license>
  <license>GPL-2.0-or-later</license> <!-- src/torcs_driver only; see LICENSE -->

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>rosgraph_msgs</depend>
  <depend>std_srvs</depend>
  <depend>eigen</depend>
  <depend>mujoco</depend>
  <depend>yaml-cpp</depend>
  <depend>fmt</depend>
  <depend>zlib</depend>
  <build_depend>cli11</build_depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
