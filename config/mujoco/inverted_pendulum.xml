<!-- InvertedPendulum (gymnasium InvertedPendulum-v4 parameters, see docs/design.md).
     Cart on a slider (x, limited to +-1 m) carrying a hinged pole (angle about +y, limited to
     +-90 deg). Joint damping 1 on both joints; masses and inertias follow from the geoms at
     MuJoCo's default density 1000 kg/m^3. The pole axis leans 1 mm in +x at its top, as in
     gymnasium's model, so an exactly upright start still falls.
     State: qpos = (x, angle), qvel = (x_dot, angle_dot). Action: cart force = 100 * ctrl,
     ctrl clipped to [-3, 3]. Timestep 0.02 s with RK4; the env applies it 2 times per step. -->
<mujoco model="inverted_pendulum">
  <compiler angle="degree" inertiafromgeom="true"/>
  <!-- No geom can collide (contype = conaffinity = 0), so skipping collision detection
       changes nothing but saves about a quarter of each mj_step. -->
  <option timestep="0.02" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <size nstack="3000"/>
  <default>
    <joint armature="0" damping="1" limited="true"/>
    <!-- contype 0: nothing collides; the only constraints are the joint limits. -->
    <geom contype="0" conaffinity="0" friction="1 0.1 0.1" rgba="0.7 0.7 0 1"/>
  </default>
  <worldbody>
    <geom name="rail" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.02 1" rgba="0.3 0.3 0.7 1"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" pos="0 0 0" range="-1 1"/>
      <geom name="cart" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.1 0.1"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0" range="-90 90"/>
        <geom name="cpole" type="capsule" fromto="0 0 0 0.001 0 0.6" size="0.049" rgba="0 0.7 0.7 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="slide" joint="slider" gear="100" ctrllimited="true" ctrlrange="-3 3"/>
  </actuator>
</mujoco>
