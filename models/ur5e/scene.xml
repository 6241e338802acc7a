<mujoco model="ur5e scene">
  <include file="ur5e.xml"/>

  <statistic center="0.3 0 0.3" extent="0.9"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="140" elevation="-25" offwidth="1280" offheight="720"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
      markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
    <material name="canvas" rgba="0.96 0.96 0.92 1"/>
  </asset>

  <worldbody>
    <light pos="0 0 2.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" size="0 0 0.05" pos="0 0 -0.004" type="plane" material="groundplane" contype="0" conaffinity="0"/>
    <!-- The canvas: a thin plate whose top face is the drawing plane. The pen passes through it without contact;
         fibo_qp moves it to the configured canvas pose at run time. -->
    <body name="canvas" mocap="true" pos="0.47 0.13 0">
      <geom name="canvas" type="box" size="0.05 0.1 0.001" pos="0 0 -0.001" material="canvas" contype="0"
        conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
