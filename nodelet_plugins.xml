<!-- rcbc's nodelets (src/nodelets/driving_nodelets.cpp): the driving loop in one process. -->
<library path="lib/librcbc_nodelets">
  <class name="rcbc/TorcsBridgeNodelet" type="rcbc_ros::TorcsBridgeNodelet" base_class_type="nodelet::Nodelet">
    <description>torcs_bridge_node as a nodelet: TORCS through SCR on vehicle/state and vehicle/command.</description>
  </class>
  <class name="rcbc/PolicyNodelet" type="rcbc_ros::PolicyNodelet" base_class_type="nodelet::Nodelet">
    <description>policy_node as a nodelet: a checkpoint turns vehicle/state into vehicle/command.</description>
  </class>
  <class name="rcbc/ExpertDriverNodelet" type="rcbc_ros::ExpertDriverNodelet" base_class_type="nodelet::Nodelet">
    <description>expert_driver_node as a nodelet: the scripted demonstrator.</description>
  </class>
</library>
