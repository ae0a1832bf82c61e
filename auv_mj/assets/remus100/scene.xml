<!--
  REMUS 100 in open water: includes the vehicle (remus100.xml) and adds light, a sea surface at
  z = 0 and a sea floor at 60 m depth (display only: contacts are disabled in the vehicle model).
  MuJoCo world frame NWU (z up): a depth of 20 m is z = -20. The keyframe "cruise" (in remus100.xml) starts the
  vehicle at 20 m depth at the design speed 1.5 m/s with the propeller at its steady rpm.

  python -m mujoco.viewer --mjcf=assets/remus100/scene.xml
  (the viewer shows the rigid body only: the hydrodynamic forces are applied by auv_mj's plant)
-->
<mujoco model="remus100 scene">
  <include file="remus100.xml"/>

  <statistic center="0 0 -20" extent="3" meansize="0.1"/>

  <visual>
    <headlight diffuse="0.5 0.55 0.6" ambient="0.25 0.3 0.35" specular="0 0 0"/>
    <rgba haze="0.05 0.25 0.4 1" fog="0.05 0.25 0.4 1"/>
    <!-- fog thins with range: the vehicle (at 20 m) and the floor 40 m below stay visible -->
    <map fogstart="15" fogend="90" znear="0.05" zfar="300"/>
    <global azimuth="140" elevation="-15"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.2 0.5 0.7" rgb2="0.02 0.1 0.2" width="512" height="3072"/>
    <texture type="2d" name="seabed" builtin="checker" mark="edge" rgb1="0.45 0.4 0.3" rgb2="0.4 0.35 0.25"
             markrgb="0.5 0.45 0.35" width="300" height="300"/>
    <material name="seabed" texture="seabed" texuniform="true" texrepeat="20 20" reflectance="0"/>
    <material name="surface" rgba="0.3 0.6 0.9 0.25"/>
  </asset>

  <worldbody>
    <!-- no shadows: the translucent sea surface would shade everything below it -->
    <light name="sun" pos="0 0 30" dir="0 0 -1" directional="true" diffuse="0.6 0.7 0.8"
           castshadow="false"/>
    <geom name="sea_surface" type="plane" size="0 0 0.05" pos="0 0 0" material="surface"
          contype="0" conaffinity="0"/>
    <geom name="sea_floor" type="plane" size="0 0 0.05" pos="0 0 -60" material="seabed"
          contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
