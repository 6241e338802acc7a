<!--
  The lab's 3-joint arm (yaw, pitch, pitch) with a pen, velocity-controlled.
  Numbers and their sources: README.md in this folder.
-->
<mujoco model="lab_arm">
  <compiler angle="radian" autolimits="true"/>

  <option integrator="implicitfast" timestep="0.0005"/>

  <default>
    <default class="lab_arm">
      <joint damping="0.01" armature="0.01" range="-3.14159265 3.14159265"/>
      <velocity kv="10" ctrlrange="-1.0 1.0" forcerange="-8 8"/>
      <default class="visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom type="capsule" group="3" contype="0" conaffinity="0"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="base" rgba="0.25 0.25 0.28 1"/>
    <material name="link" rgba="0.85 0.45 0.1 1"/>
    <material name="joint" rgba="0.15 0.15 0.15 1"/>
    <material name="pen" rgba="0.1 0.2 0.8 1"/>
  </asset>

  <worldbody>
    <body name="base" childclass="lab_arm">
      <geom class="visual" type="cylinder" size="0.05 0.01" pos="0 0 0.01" material="base"/>
      <body name="link_1" pos="0 0 0.02">
        <joint name="joint_1" axis="0 0 1"/>
        <inertial pos="0 0 0.05" mass="0.4" diaginertia="0.0006 0.0006 0.0003"/>
        <geom class="visual" type="cylinder" size="0.025 0.0575" pos="0 0 0.0575" material="link"/>
        <geom class="visual" fromto="0 0 0.115 0.04 0 0.115" size="0.018" material="link"/>
        <body name="link_2" pos="0.04 0 0.115">
          <joint name="joint_2" axis="0 -1 0"/>
          <inertial pos="0.075 0 0" mass="0.2" diaginertia="0.00005 0.0004 0.0004"/>
          <geom class="visual" type="cylinder" size="0.022 0.02" zaxis="0 1 0" material="joint"/>
          <geom class="visual" fromto="0 0 0 0.15 0 0" size="0.015" material="link"/>
          <body name="link_3" pos="0.15 0 0">
            <joint name="joint_3" axis="0 -1 0"/>
            <inertial pos="0.06 0 0" mass="0.15" diaginertia="0.00003 0.0002 0.0002"/>
            <geom class="visual" type="cylinder" size="0.018 0.018" zaxis="0 1 0" material="joint"/>
            <geom class="visual" fromto="0 0 0 0.09 0 0" size="0.012" material="link"/>
            <geom name="pen" class="visual" type="cylinder" fromto="0.07 0 0 0.117 0 0" size="0.005" material="pen"/>
            <geom class="visual" type="sphere" pos="0.117 0 0" size="0.003" material="pen"/>
            <site name="pen_tip" pos="0.12 0 0" size="0.003" rgba="1 0 0 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity class="lab_arm" name="joint_1" joint="joint_1"/>
    <velocity class="lab_arm" name="joint_2" joint="joint_2"/>
    <velocity class="lab_arm" name="joint_3" joint="joint_3"/>
  </actuator>

  <sensor>
    <jointpos name="joint_1_pos" joint="joint_1"/>
    <jointpos name="joint_2_pos" joint="joint_2"/>
    <jointpos name="joint_3_pos" joint="joint_3"/>
    <jointvel name="joint_1_vel" joint="joint_1"/>
    <jointvel name="joint_2_vel" joint="joint_2"/>
    <jointvel name="joint_3_vel" joint="joint_3"/>
    <actuatorfrc name="joint_1_effort" actuator="joint_1"/>
    <actuatorfrc name="joint_2_effort" actuator="joint_2"/>
    <actuatorfrc name="joint_3_effort" actuator="joint_3"/>
  </sensor>

  <custom>
    <!-- Joint acceleration limits [rad/s^2], one per joint in joint order. Velocity limits are the actuators' ctrlrange. -->
    <numeric name="acceleration_limit" data="4.0 4.0 4.0"/>
  </custom>

  <keyframe>
    <key name="home" qpos="0 0.43 -2.22" ctrl="0 0 0"/>
  </keyframe>
</mujoco>
