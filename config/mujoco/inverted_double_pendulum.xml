<!-- InvertedDoublePendulum (gymnasium InvertedDoublePendulum-v4 parameters, see
     docs/design.md). Cart on a slider (x, limited to +-1 m, limit margin 0.01)
     carrying two 0.6 m capsule poles (radius 0.045) on unlimited hinges about +y; damping
     0.05 on every joint. Masses and inertias follow from the geoms at density 1000 kg/m^3.
     Gravity has a 1e-5 m/s^2 x component, as in gymnasium's model, so an exactly upright
     start still falls. The site "tip" marks the free end of the second pole.
     State: qpos = (x, angle1, angle2 relative to pole 1), qvel likewise. Action: cart force =
     500 * ctrl, ctrl clipped to [-1, 1]. Timestep 0.01 s with RK4; the env applies it 5 times
     per step. -->
<mujoco model="inverted_double_pendulum">
  <compiler angle="degree" inertiafromgeom="true"/>
  <!-- No geom can collide (contype = conaffinity = 0), so skipping collision detection
       changes nothing but saves about a quarter of each mj_step. -->
  <option timestep="0.01" integrator="RK4" gravity="1e-5 0 -9.81">
    <flag contact="disable"/>
  </option>
  <size nstack="3000"/>
  <default>
    <joint damping="0.05"/>
    <geom contype="0" conaffinity="0" friction="1 0.1 0.1" rgba="0.7 0.7 0 1"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" pos="0 0 -3.0" size="40 40 40" rgba="0.8 0.9 0.8 1"/>
    <geom name="rail" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.02 1" rgba="0.3 0.3 0.7 1"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" pos="0 0 0" limited="true" range="-1 1" margin="0.01"/>
      <geom name="cart" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.1 0.1"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0" limited="false"/>
        <geom name="cpole" type="capsule" fromto="0 0 0 0 0 0.6" size="0.045" rgba="0 0.7 0.7 1"/>
        <body name="pole2" pos="0 0 0.6">
          <joint name="hinge2" type="hinge" axis="0 1 0" pos="0 0 0" limited="false"/>
          <geom name="cpole2" type="capsule" fromto="0 0 0 0 0 0.6" size="0.045" rgba="0 0.7 0.7 1"/>
          <site name="tip" pos="0 0 0.6" size="0.01 0.01"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="slide" joint="slider" gear="500" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
