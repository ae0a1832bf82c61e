# NPS AUV II: the vehicle file. Every parameter of the hydrodynamic model, with its unit.
# Source of every number: README.md in this folder (Healey & Lienard 1993 via MSS npsauv.m).
# Units SI, angles in rad; body frame FRD about CO (the centre of buoyancy), world NED.
name: npsauv2
description: NPS AUV II (Healey & Lienard 1993)
mjcf: npsauv2.xml
scene: scene.xml
model: healey_lienard          # the hydrodynamic model kind (auv_mj.vehicle.models)
design_speed: 1.8288          # m/s (6 ft/s)
rpm_limits:                     # m/s -> rpm: the propeller limit of the protocol's runs at a speed
  5.0: 4500.0                   # 5 m/s needs 3979 rpm, above the vehicle's 1500 (configs, bench)
actuators:                      # MJCF actuator names, in the order the plant reads activations;
                                # plane: the controller loop that commands the fin (none: held at 0)
  - {name: rudder, kind: fin, plane: steering}
  - {name: stern_planes, kind: fin, plane: diving}
  - {name: bow_plane_port, kind: fin}
  - {name: bow_plane_starboard, kind: fin}
  - {name: propeller, kind: propeller}
parameters:
  rho: 1025.0    # kg/m^3, water density
  length: 5.3    # m, reference length L
  g: 9.81    # m/s^2
  weight: 53400.0    # N
  buoyancy: 53400.0    # N
  r_g: [0.0, 0.0, 0.061]    # m, CG from CO, FRD
  r_b: [0.0, 0.0, 0.0]    # m, CB from CO, FRD
  ix: 2038.0    # kg m^2, about CO, FRD (products as Fossen signs them)
  iy: 13587.0    # kg m^2, about CO, FRD (products as Fossen signs them)
  iz: 13587.0    # kg m^2, about CO, FRD (products as Fossen signs them)
  ixy: -13.58    # kg m^2, about CO, FRD (products as Fossen signs them)
  iyz: -13.58    # kg m^2, about CO, FRD (products as Fossen signs them)
  ixz: -13.58    # kg m^2, about CO, FRD (products as Fossen signs them)
  cdy: 0.5    # -, cross-flow drag coefficient (sway)
  cdz: 0.6    # -, cross-flow drag coefficient (heave)
  hull_height: 0.53    # m, cross-flow section height Hx
  hull_breadth: 0.53    # m, cross-flow section breadth Bx
  n_strips: 11    # -, cross-flow strips over L
  cd0: 0.00385    # -, hull drag coefficient of the propeller model
  prop_speed_ratio: 0.012    # m/rad, steady u = ratio * n_p
  thrust_coeff: 0.008    # -, Ct = thrust_coeff L^2 |prop| prop / 2
  min_speed_guard: 0.01    # m/s, |u_r| floor in the propeller advance ratio
  fin_limit_rad: 0.3490658503988659    # rad, fin command and angle limit (20 deg)
  fin_time_constant: 0.1    # s, fin servo lag
  prop_time_constant: 0.1    # s, propeller lag
  rpm_limit: 1500.0    # rpm, propeller limit
  coefficients:                 # non-dimensional (primed); made dimensional with rho L^k / 2
    # surge
    Xpp: 0.007
    Xqq: -0.015
    Xrr: 0.004
    Xpr: 0.00075
    Xudot: -0.0076
    Xwq: -0.2
    Xvp: -0.003
    Xvr: 0.02
    Xqds: 0.025
    Xqdb2: -0.0013
    Xrdr: -0.001
    Xvv: 0.053
    Xww: 0.17
    Xvdr: 0.0017
    Xwds: 0.046
    Xwdb2: 0.005
    Xdsds: -0.01
    Xdrdr: -0.01
    Xqdsn: 0.002
    Xwdsn: 0.0035
    Xdsdsn: -0.0016
    # sway
    Ypdot: 0.00012
    Yrdot: 0.0012
    Ypq: 0.004
    Yqr: -0.0065
    Yvdot: -0.055
    Yp: 0.003
    Yr: 0.03
    Yvq: 0.024
    Ywp: 0.23
    Ywr: -0.019
    Yv: -0.1
    Yvw: 0.068
    Ydr: 0.027
    # heave
    Zqdot: -0.0068
    Zpp: 0.00013
    Zpr: 0.0067
    Zrr: -0.0074
    Zwdot: -0.24
    Zq: -0.14
    Zvp: -0.048
    Zvr: 0.045
    Zw: -0.3
    Zvv: -0.068
    Zds: -0.073
    Zdb2: -0.013
    Zqn: -0.0029
    Zwn: -0.0051
    Zdsn: -0.01
    # roll
    Kpdot: -0.001
    Krdot: -3.4e-05
    Kpq: -6.9e-05
    Kqr: 0.017
    Kvdot: 0.00012
    Kp: -0.011
    Kr: -0.00084
    Kvq: -0.0051
    Kwp: -0.00013
    Kwr: 0.014
    Kv: 0.0031
    Kvw: -0.19
    Kdb2: 0.0
    Kpn: -0.00057
    Kprop: 0.0
    # pitch
    Mqdot: -0.017
    Mpp: 5.3e-05
    Mpr: 0.005
    Mrr: 0.0029
    Mwdot: -0.0068
    Muq: -0.068
    Mvp: 0.0012
    Mvr: 0.017
    Muw: 0.1
    Mvv: -0.026
    Mds: -0.041
    Mdb2: 0.0035
    Mqn: -0.0016
    Mwn: -0.0029
    Mdsn: -0.0052
    # yaw
    Npdot: -3.4e-05
    Nrdot: -0.0034
    Npq: -0.021
    Nqr: 0.0027
    Nvdot: 0.0012
    Np: -0.00084
    Nr: -0.016
    Nvq: -0.01
    Nwp: -0.017
    Nwr: 0.0074
    Nv: -0.0074
    Nvw: -0.027
    Ndr: -0.013
    Nprop: 0.0
