# REMUS 100: the vehicle file. Every parameter of the remus100 model kind, with its unit.
# Source of every number: README.md in this folder (T. I. Fossen's MSS remus100.m, commit 6bca794,
# and the MSS helpers it calls). Units SI, angles in rad; body frame FRD about CO (the centre of
# the spheroid, also the CB), world NED.
name: remus100
description: REMUS 100 (Fossen's MSS remus100.m)
mjcf: remus100.xml
scene: scene.xml
model: remus100               # the hydrodynamic model kind (auv_mj.vehicle.models)
design_speed: 1.5             # m/s (cruise; the file's top speed is 2.5 m/s at 1525 rpm)
actuators:                    # MJCF actuator names, in the order the plant reads them;
                              # plane: the controller loop that commands the fin
  - {name: rudder, kind: fin, plane: steering}
  - {name: stern_planes, kind: fin, plane: diving}
  - {name: propeller, kind: propeller}
parameters:
  rho: 1026.0                   # kg/m^3, water density (remus100.m: propeller, fins)
  rho_rigid_body: 1025.0        # kg/m^3, spheroid.m's density (mass, inertia, weight)
  rho_added_mass: 1026.0        # kg/m^3, imlay61.m's density
  rho_lift_drag: 1026.0         # kg/m^3, forceLiftDrag.m's density
  rho_cross_flow: 1025.0        # kg/m^3, crossFlowDrag.m's density
  latitude_deg: 63.446827       # deg, latitude of the WGS-84 gravity (Trondheim)
  length: 1.6                   # m, hull length L
  diameter: 0.19                # m, hull diameter D
  planform_fraction: 0.7        # -, planform area S = 0.7 L D
  spheroid_scale: 1.0096        # -, spheroid semi-axes a = 1.0096 L/2, b = 1.0096 D/2
  roll_added_inertia_ratio: 0.3  # -, A44 = 0.3 Ix
  r_g: [0.0, 0.0, 0.02]         # m, CG from CO, FRD
  r_b: [0.0, 0.0, 0.0]          # m, CB from CO, FRD
  hull_cd: 0.42                 # -, parasitic drag coefficient on pi b^2 (Allen et al. 2000)
  oswald_efficiency: 0.3        # -, e of the induced drag CL^2 / (pi e AR) (coeffLiftDrag.m)
  prop_diameter: 0.14           # m (5.5 in)
  thrust_deduction: 0.1         # -, t
  advance_speed_ratio: 0.944    # -, Va = 0.944 U (1 - wake fraction)
  ja_max: 0.6632                # -, advance number at 2.5 m/s and 1525 rpm
  kt_0: 0.4566                  # -, Wageningen B3-71.8 KT at Ja = 0
  kq_0: 0.07                    # -, KQ at Ja = 0
  kt_max: 0.1798                # -, KT at Ja = ja_max
  kq_max: 0.0312                # -, KQ at Ja = ja_max
  roll_moment_scale: 0.1        # -, propeller roll moment K_prop / 10
  rudder_area: 0.0133           # m^2, A_r = 2 S_fin, S_fin = 0.00665
  stern_plane_area: 0.0133      # m^2, A_s = 2 S_fin
  cl_delta_r: 0.5               # -, rudder lift coefficient
  cl_delta_s: 0.7               # -, stern-plane lift coefficient
  t_surge: 20.0                 # s, T1
  t_sway: 20.0                  # s, T2 (heave T3 = T2)
  zeta_roll: 0.3                # -, relative damping ratio in roll
  zeta_pitch: 0.8               # -, relative damping ratio in pitch
  t_yaw: 1.0                    # s, T6
  surge_damping_decay: 3.0      # s/m, D11 exp(-3 U_g)
  cross_flow_strips: 20         # -, dx = L/20 (21 stations from -L/2 to L/2)
  kinematic_viscosity: 1.0e-6   # m^2/s, Re = U_cf L / nu (cylinderDrag.m)
  fin_limit_rad: 0.3490658503988659  # rad, rudder and stern-plane saturation (20 deg)
  rpm_limit: 1525.0             # rpm, propeller saturation
  fin_time_constant: 0.0        # s, fin servo lag (0: none, as in the file)
  prop_time_constant: 0.0       # s, propeller lag (0: none, as in the file)
