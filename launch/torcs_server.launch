<!-- TORCS in console mode with rcbc's SCR robot for any SCR client (snakeoil, gym_torcs, the
     championship clients, your own): no bridge, no ROS topics. docs/torcs_server.md.
       roslaunch rcbc torcs_server.launch mode:=sync instances:=2 -->
<launch>
  <arg name="port" default="3001" doc="UDP port of the first instance; instance i listens on port + i"/>
  <arg name="track" default="g-track-1" doc="TORCS track name (a directory under /usr/share/games/torcs/tracks/CATEGORY/)"/>
  <arg name="track_category" default="road" doc="track category: road, oval or dirt"/>
  <arg name="laps" default="3" doc="laps per race"/>
  <arg name="mode" default="timed" doc="timed: the stock server (10 ms of real time per tick, then the last action again); sync: TORCS waits for every action (reproducible)"/>
  <arg name="instances" default="1" doc="TORCS processes, one car each, on consecutive ports"/>
  <arg name="episodes" default="0" doc="races per instance (a finished race starts again); 0: for ever"/>
  <arg name="actions" default="stock" doc="stock: clamp values, ignore unknown keys, focus outside +-90 = no focus reading; strict: any of these brakes"/>
  <arg name="client_timeout" default="1.0" doc="sync mode: s without an action before TORCS carries on in timed mode"/>
  <arg name="client_gone" default="30.0" doc="s without a datagram from the client before its race ends (TORCS frees the port); 0: never"/>
  <arg name="bind" default="127.0.0.1" doc="IPv4 address to listen on (0.0.0.0: every interface)"/>

  <node pkg="rcbc" type="torcs_server" name="torcs_server" output="screen" required="true"
        args="--port $(arg port) --track $(arg track) --category $(arg track_category) --laps $(arg laps)
              --mode $(arg mode) --instances $(arg instances) --episodes $(arg episodes) --actions $(arg actions)
              --client-timeout $(arg client_timeout) --client-gone $(arg client_gone) --bind $(arg bind)"/>
</launch>
