<!--
  NPS AUV II (Healey & Lienard 1993, as carried in Fossen's MSS npsauv.m): the vehicle only.
  Units SI, angles in radians. Frames: MuJoCo world NWU (x north, y west, z up), body FLU
  (x forward, y port, z up), body origin at the centre of buoyancy CO. The hydrodynamic model is
  written in NED/FRD; auv_mj.vehicle.frames converts. Where every number comes from: README.md.

  MuJoCo integrates the rigid body (mass, inertia, gravity at the CG). Hydrodynamics, added mass and
  buoyancy are applied by auv_mj.plant.mujoco_plant; MuJoCo's own fluid model is off (density 0).
  The actuators produce no force themselves: each integrates its first-order servo lag, and its
  activation is the actual fin angle (rad) or shaft speed (rpm) that the hydrodynamic model reads.
-->
<mujoco model="npsauv2">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.05" integrator="RK4" gravity="0 0 -9.81" density="0" viscosity="0">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="npsauv2">
      <geom contype="0" conaffinity="0" group="1"/>
      <site group="3"/>
      <default class="fin">
        <geom type="box" material="fin"/>
        <general dyntype="filter" dynprm="0.1" gainprm="0" biasprm="0 0 0"
                 ctrlrange="-0.3490658503988659 0.3490658503988659"
                 actlimited="true" actrange="-0.3490658503988659 0.3490658503988659"/>
      </default>
      <default class="propeller">
        <geom material="propeller"/>
        <general dyntype="filter" dynprm="0.1" gainprm="0" biasprm="0 0 0"
                 ctrlrange="-1500 1500" actlimited="true" actrange="-1500 1500"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="hull" rgba="0.95 0.75 0.1 1" specular="0.3" shininess="0.4"/>
    <material name="fin" rgba="0.15 0.15 0.18 1"/>
    <material name="propeller" rgba="0.6 0.6 0.65 1" specular="0.8"/>
    <!-- the display hull: a torpedo 5.3 m x 0.53 m (Myring-type nose, parallel mid-body, tapered
         afterbody) written by scripts/hull_mesh.py; display only (the inertia is explicit) -->
    <mesh name="hull" file="hull.obj"/>
  </asset>

  <!-- display: the control surfaces a recording turns (auv_mj.record.geometry): body = "ACTUATOR
       hinge axis in FLU"; positive rudder about +z_FRD (0 0 -1 in FLU), positive planes about +y_FRD -->
  <custom>
    <text name="surface:rudder_upper" data="rudder 0 0 -1"/>
    <text name="surface:rudder_lower" data="rudder 0 0 -1"/>
    <text name="surface:stern_plane_port" data="stern_planes 0 -1 0"/>
    <text name="surface:stern_plane_starboard" data="stern_planes 0 -1 0"/>
    <text name="surface:bow_plane_port" data="bow_plane_port 0 -1 0"/>
    <text name="surface:bow_plane_starboard" data="bow_plane_starboard 0 -1 0"/>
  </custom>

  <worldbody>
    <body name="hull" childclass="npsauv2">
      <freejoint name="root"/>
      <!-- mass = W/g = 53400/9.81; CG 0.061 m below CO; inertia about the CG (FLU) converted from the
           reference's inertia about CO: I_G = I_CO - m (|r_G|^2 E - r_G r_G^T) -->
      <inertial pos="0 0 -0.061" mass="5443.425076452599"
                fullinertia="2017.7450152905199 13566.74501529052 13587 -13.58 -13.58 13.58"/>
      <geom name="hull" type="mesh" mesh="hull" material="hull"/>
      <site name="co" pos="0 0 0" size="0.05"/>
      <!-- chase camera: follows the vehicle's position (world-fixed orientation), behind and above
           on the starboard quarter, looking at the hull -->
      <camera name="chase" mode="track" pos="-9 -5 3" xyaxes="0.5 -0.866 0 0.2 0.115 0.973"/>
      <site name="cg" pos="0 0 -0.061" size="0.05" rgba="1 0 0 1"/>

      <!-- control surfaces: body frames at the hinge lines (display geometry, see README) -->
      <body name="rudder_upper" pos="-2.25 0 0.24">
        <geom name="rudder_upper" class="fin" pos="-0.06 0 0.15" size="0.125 0.01 0.15"/>
        <site name="rudder" size="0.02"/>
      </body>
      <body name="rudder_lower" pos="-2.25 0 -0.24">
        <geom name="rudder_lower" class="fin" pos="-0.06 0 -0.15" size="0.125 0.01 0.15"/>
      </body>
      <body name="stern_plane_port" pos="-2.25 0.24 0">
        <geom name="stern_plane_port" class="fin" pos="-0.06 0.15 0" size="0.125 0.15 0.01"/>
        <site name="stern_planes" size="0.02"/>
      </body>
      <body name="stern_plane_starboard" pos="-2.25 -0.24 0">
        <geom name="stern_plane_starboard" class="fin" pos="-0.06 -0.15 0" size="0.125 0.15 0.01"/>
      </body>
      <body name="bow_plane_port" pos="1.75 0.24 0">
        <geom name="bow_plane_port" class="fin" pos="-0.05 0.12 0" size="0.1 0.12 0.01"/>
        <site name="bow_plane_port" size="0.02"/>
      </body>
      <body name="bow_plane_starboard" pos="1.75 -0.24 0">
        <geom name="bow_plane_starboard" class="fin" pos="-0.05 -0.12 0" size="0.1 0.12 0.01"/>
        <site name="bow_plane_starboard" size="0.02"/>
      </body>
      <body name="propeller" pos="-2.68 0 0">
        <geom name="propeller_hub" class="propeller" type="cylinder" size="0.06 0.05" zaxis="1 0 0"/>
        <geom name="propeller_blade_1" class="propeller" type="box" size="0.015 0.02 0.16" pos="0 0 0.1"/>
        <geom name="propeller_blade_2" class="propeller" type="box" size="0.015 0.02 0.16"
              pos="0 0.0866 -0.05" euler="2.0943951 0 0"/>
        <geom name="propeller_blade_3" class="propeller" type="box" size="0.015 0.02 0.16"
              pos="0 -0.0866 -0.05" euler="-2.0943951 0 0"/>
        <site name="propeller" size="0.02"/>
      </body>
    </body>
  </worldbody>

  <!-- order matters: the plant reads activations as [delta_r, delta_s, delta_bp, delta_bs, n_rpm] -->
  <actuator>
    <general name="rudder" class="fin" site="rudder"/>
    <general name="stern_planes" class="fin" site="stern_planes"/>
    <general name="bow_plane_port" class="fin" site="bow_plane_port"/>
    <general name="bow_plane_starboard" class="fin" site="bow_plane_starboard"/>
    <general name="propeller" class="propeller" site="propeller"/>
  </actuator>

  <!-- cruise: 20 m depth (z = -20 in NWU), the design speed 1.8288 m/s, the propeller at its steady
       1455.3 rpm = 1.8288 / 0.012 rad/s (the batch models drop keyframes and set their own state) -->
  <keyframe>
    <key name="cruise" qpos="0 0 -20 1 0 0 0" qvel="1.8288 0 0 0 0 0"
         act="0 0 0 0 1455.3128" ctrl="0 0 0 0 1455.3128"/>
  </keyframe>
</mujoco>
