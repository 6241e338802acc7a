<!--
  A 6-joint arm with the proportions of a Universal Robots UR5e, holding a pen; velocity-controlled.
  Primitive geoms only. Numbers and their sources: README.md in this folder.
-->
<mujoco model="ur5e">
  <compiler angle="radian" autolimits="true"/>

  <option integrator="implicitfast" timestep="0.0005"/>

  <default>
    <default class="ur5e">
      <joint axis="0 1 0" damping="0.1" armature="0.1" range="-6.28318531 6.28318531" actuatorgravcomp="true"/>
      <velocity kv="300" ctrlrange="-3.14159265 3.14159265" forcerange="-150 150"/>
      <default class="size1">
        <velocity kv="100" forcerange="-28 28"/>
      </default>
      <default class="visual">
        <geom type="cylinder" contype="0" conaffinity="0" group="2" density="0"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="base" rgba="0.25 0.25 0.28 1"/>
    <material name="cap" rgba="0.45 0.65 0.8 1"/>
    <material name="link" rgba="0.75 0.77 0.8 1"/>
    <material name="joint" rgba="0.2 0.2 0.22 1"/>
    <material name="pen" rgba="0.1 0.2 0.8 1"/>
  </asset>

  <worldbody>
    <body name="base" childclass="ur5e">
      <geom class="visual" size="0.075 0.045" pos="0 0 0.045" material="base"/>
      <geom class="visual" size="0.06 0.04" pos="0 0 0.1" material="link"/>
      <body name="shoulder_link" pos="0 0 0.1625" gravcomp="1">
        <joint name="shoulder_pan" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="3.761" diaginertia="0.01044 0.01044 0.00677"/>
        <geom class="visual" size="0.06 0.05" pos="0 0 -0.02" material="link"/>
        <geom class="visual" fromto="0 0 0 0 0.075 0" size="0.06" material="link"/>
        <geom class="visual" fromto="0 0.075 0 0 0.205 0" size="0.0605" material="cap"/>
        <body name="upper_arm_link" pos="0 0.138 0" quat="0.70710678 0 0.70710678 0" gravcomp="1">
          <joint name="shoulder_lift"/>
          <inertial pos="0 0 0.2125" mass="8.058" diaginertia="0.1272 0.1272 0.01175"/>
          <geom class="visual" fromto="0 0 0.05 0 0 0.375" size="0.045" material="link"/>
          <geom class="visual" fromto="0 -0.06 0 0 0.06 0" size="0.061" material="joint"/>
          <body name="forearm_link" pos="0 -0.131 0.425" gravcomp="1">
            <joint name="elbow" range="-3.14159265 3.14159265"/>
            <inertial pos="0 0 0.15" mass="2.846" diaginertia="0.03758 0.03758 0.002277"/>
            <geom class="visual" fromto="0 -0.055 0 0 0.075 0" size="0.05" material="link"/>
            <geom class="visual" fromto="0 0.075 0 0 0.19 0" size="0.0505" material="cap"/>
            <geom class="visual" fromto="0 0 0.04 0 0 0.36" size="0.035" material="link"/>
            <body name="wrist_1_link" pos="0 0 0.3922" quat="0.70710678 0 0.70710678 0" gravcomp="1">
              <joint name="wrist_1"/>
              <inertial pos="0 0.063 0" mass="1.37" diaginertia="0.002338 0.001387 0.002338"/>
              <geom class="visual" fromto="0 -0.045 0 0 0.08 0" size="0.04" material="link"/>
              <geom class="visual" fromto="0 -0.055 0 0 -0.045 0" size="0.0405" material="cap"/>
              <body name="wrist_2_link" pos="0 0.1263 0" gravcomp="1">
                <joint name="wrist_2" axis="0 0 1"/>
                <inertial pos="0 0 0.05" mass="1.3" diaginertia="0.002218 0.002218 0.001316"/>
                <geom class="visual" fromto="0 0 -0.045 0 0 0.06" size="0.04" material="link"/>
                <geom class="visual" fromto="0 0 -0.055 0 0 -0.045" size="0.0405" material="cap"/>
                <body name="wrist_3_link" pos="0 0 0.0997" gravcomp="1">
                  <joint name="wrist_3"/>
                  <inertial pos="0 0.07 0" mass="0.365" diaginertia="0.0001947 0.000292 0.0001947"/>
                  <geom class="visual" fromto="0 -0.04 0 0 0.085 0" size="0.04" material="link"/>
                  <geom class="visual" fromto="0 0.085 0 0 0.0996 0" size="0.032" material="joint"/>
                  <!-- The pen in its holder, on the flange (0.0996 m along the wrist_3 axis), along that axis. -->
                  <body name="pen" pos="0 0.0996 0" gravcomp="1">
                    <inertial pos="0 0.05 0" mass="0.05" diaginertia="4e-5 1e-6 4e-5"/>
                    <geom class="visual" fromto="0 0 0 0 0.03 0" size="0.02" material="joint"/>
                    <geom name="pen" class="visual" fromto="0 0.03 0 0 0.097 0" size="0.005" material="pen"/>
                    <geom class="visual" type="sphere" pos="0 0.097 0" size="0.003" material="pen"/>
                    <!-- The pen tip; its z axis is the pen axis, pointing out of the tip. -->
                    <site name="pen_tip" pos="0 0.1 0" zaxis="0 1 0" size="0.003" rgba="1 0 0 1"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity class="ur5e" name="shoulder_pan" joint="shoulder_pan"/>
    <velocity class="ur5e" name="shoulder_lift" joint="shoulder_lift"/>
    <velocity class="ur5e" name="elbow" joint="elbow"/>
    <velocity class="size1" name="wrist_1" joint="wrist_1"/>
    <velocity class="size1" name="wrist_2" joint="wrist_2"/>
    <velocity class="size1" name="wrist_3" joint="wrist_3"/>
  </actuator>

  <sensor>
    <jointpos name="shoulder_pan_pos" joint="shoulder_pan"/>
    <jointpos name="shoulder_lift_pos" joint="shoulder_lift"/>
    <jointpos name="elbow_pos" joint="elbow"/>
    <jointpos name="wrist_1_pos" joint="wrist_1"/>
    <jointpos name="wrist_2_pos" joint="wrist_2"/>
    <jointpos name="wrist_3_pos" joint="wrist_3"/>
    <jointvel name="shoulder_pan_vel" joint="shoulder_pan"/>
    <jointvel name="shoulder_lift_vel" joint="shoulder_lift"/>
    <jointvel name="elbow_vel" joint="elbow"/>
    <jointvel name="wrist_1_vel" joint="wrist_1"/>
    <jointvel name="wrist_2_vel" joint="wrist_2"/>
    <jointvel name="wrist_3_vel" joint="wrist_3"/>
    <actuatorfrc name="shoulder_pan_effort" actuator="shoulder_pan"/>
    <actuatorfrc name="shoulder_lift_effort" actuator="shoulder_lift"/>
    <actuatorfrc name="elbow_effort" actuator="elbow"/>
    <actuatorfrc name="wrist_1_effort" actuator="wrist_1"/>
    <actuatorfrc name="wrist_2_effort" actuator="wrist_2"/>
    <actuatorfrc name="wrist_3_effort" actuator="wrist_3"/>
  </sensor>

  <custom>
    <!-- Joint acceleration limits [rad/s^2], one per joint in joint order. Velocity limits are the actuators' ctrlrange. -->
    <numeric name="acceleration_limit" data="4.0 4.0 4.0 8.0 8.0 8.0"/>
  </custom>

  <keyframe>
    <key name="home" qpos="0 -1.4 2.1 -2.27079633 -1.57079633 0" ctrl="0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
