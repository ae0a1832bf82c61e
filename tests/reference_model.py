"""An independent implementation of the NPS AUV II equations, for verification only.

Written from `shared/reference/npsauv2-model.md` without importing anything from ``auv_mj``: plain
scalar Python, the full 6x6 mass matrix M = M_RB + M_A, the reference's X_h ... N_h *including* the
rigid-body terms (with the corrected Z_h and M_h signs of section 6), restoring forces from weight at
the CG and buoyancy at the CB, first-order actuator lags, and eta_dot = J(eta) nu. Integrated with
scipy's DOP853 at tight tolerances, segment by segment with zero-order-hold commands.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

RHO, L, G = 1025.0, 5.3, 9.81
W = B = 53400.0
MASS = W / G
XG, YG, ZG = 0.0, 0.0, 0.061
IX, IY, IZ = 2038.0, 13587.0, 13587.0
IXY = IYZ = IXZ = -13.58
R2, R3, R4, R5 = (0.5 * RHO * L**k for k in (2, 3, 4, 5))
FIN_LIMIT = math.radians(20.0)
T_FIN = T_PROP = 0.1

C = dict(
    Xpp=7.0e-3, Xqq=-1.5e-2, Xrr=4.0e-3, Xpr=7.5e-4, Xudot=-7.6e-3, Xwq=-2.0e-1, Xvp=-3.0e-3,
    Xvr=2.0e-2, Xqds=2.5e-2, Xqdb2=-1.3e-3, Xrdr=-1.0e-3, Xvv=5.3e-2, Xww=1.7e-1, Xvdr=1.7e-3,
    Xwds=4.6e-2, Xwdb2=0.5e-2, Xdsds=-1.0e-2, Xdrdr=-1.0e-2, Xqdsn=2.0e-3, Xwdsn=3.5e-3,
    Xdsdsn=-1.6e-3,
    Ypdot=1.2e-4, Yrdot=1.2e-3, Ypq=4.0e-3, Yqr=-6.5e-3, Yvdot=-5.5e-2, Yp=3.0e-3, Yr=3.0e-2,
    Yvq=2.4e-2, Ywp=2.3e-1, Ywr=-1.9e-2, Yv=-1.0e-1, Yvw=6.8e-2, Ydr=2.7e-2,
    Zqdot=-6.8e-3, Zpp=1.3e-4, Zpr=6.7e-3, Zrr=-7.4e-3, Zwdot=-2.4e-1, Zq=-1.4e-1, Zvp=-4.8e-2,
    Zvr=4.5e-2, Zw=-3.0e-1, Zvv=-6.8e-2, Zds=-7.3e-2, Zdb2=-1.3e-2, Zqn=-2.9e-3, Zwn=-5.1e-3,
    Zdsn=-1.0e-2,
    Kpdot=-1.0e-3, Krdot=-3.4e-5, Kpq=-6.9e-5, Kqr=1.7e-2, Kvdot=1.2e-4, Kp=-1.1e-2, Kr=-8.4e-4,
    Kvq=-5.1e-3, Kwp=-1.3e-4, Kwr=1.4e-2, Kv=3.1e-3, Kvw=-1.9e-1, Kdb2=0.0, Kpn=-5.7e-4,
    Kprop=0.0,
    Mqdot=-1.7e-2, Mpp=5.3e-5, Mpr=5.0e-3, Mrr=2.9e-3, Mwdot=-6.8e-3, Muq=-6.8e-2, Mvp=1.2e-3,
    Mvr=1.7e-2, Muw=1.0e-1, Mvv=-2.6e-2, Mds=-4.1e-2, Mdb2=3.5e-3, Mqn=-1.6e-3, Mwn=-2.9e-3,
    Mdsn=-5.2e-3,
    Npdot=-3.4e-5, Nrdot=-3.4e-3, Npq=-2.1e-2, Nqr=2.7e-3, Nvdot=1.2e-3, Np=-8.4e-4, Nr=-1.6e-2,
    Nvq=-1.0e-2, Nwp=-1.7e-2, Nwr=7.4e-3, Nv=-7.4e-3, Nvw=-2.7e-2, Ndr=-1.3e-2, Nprop=0.0,
)


def mass_matrix() -> np.ndarray:
    """M = M_RB + M_A about CO (FRD)."""
    m = MASS
    mrb = np.array([
        [m, 0, 0, 0, m * ZG, -m * YG],
        [0, m, 0, -m * ZG, 0, m * XG],
        [0, 0, m, m * YG, -m * XG, 0],
        [0, -m * ZG, m * YG, IX, -IXY, -IXZ],
        [m * ZG, 0, -m * XG, -IXY, IY, -IYZ],
        [-m * YG, m * XG, 0, -IXZ, -IYZ, IZ],
    ])
    a = np.array([
        [C["Xudot"], 0, 0, 0, 0, 0],
        [0, C["Yvdot"], 0, C["Ypdot"], 0, C["Yrdot"]],
        [0, 0, C["Zwdot"], 0, C["Zqdot"], 0],
        [0, C["Kvdot"], 0, C["Kpdot"], 0, C["Krdot"]],
        [0, 0, C["Mwdot"], 0, C["Mqdot"], 0],
        [0, C["Nvdot"], 0, C["Npdot"], 0, C["Nrdot"]],
    ])
    t = np.diag([1, 1, 1, L, L, L])
    return mrb - R3 * t @ a @ t


M_INV = np.linalg.inv(mass_matrix())


def forces(nu, eta, dr, ds, dbp, dbs, n_rpm):
    """Right-hand side M nu_dot = tau (FRD), no current (u_r = u)."""
    u, v, w, p, q, r = nu
    phi, theta = eta[3], eta[4]
    mp = MASS / R3
    c = C
    xh = (R2 * (c["Xvv"] * v**2 + c["Xww"] * w**2)
          + R3 * ((mp + c["Xvr"]) * v * r + (c["Xwq"] - mp) * w * q + c["Xvp"] * v * p)
          + R4 * ((mp * XG / L + c["Xqq"]) * q**2 + (mp * XG / L + c["Xrr"]) * r**2
                  - mp * YG / L * p * q + (c["Xpr"] - mp * ZG / L) * p * r + c["Xpp"] * p**2))
    yh = (R2 * (c["Yv"] * u * v + c["Yvw"] * v * w)
          + R3 * (c["Yp"] * u * p + c["Yr"] * u * r + c["Yvq"] * v * q + c["Ywp"] * w * p
                  + c["Ywr"] * w * r)
          + R4 * (c["Ypq"] * p * q + c["Yqr"] * q * r)
          - MASS * (u * r - w * p + XG * p * q - YG * (p**2 + r**2) + ZG * q * r))
    zh = (R2 * (c["Zw"] * w * u + c["Zvv"] * v**2)
          + R3 * (c["Zq"] * u * q + c["Zvp"] * v * p + c["Zvr"] * v * r)
          + R4 * (c["Zpp"] * p**2 + c["Zpr"] * p * r + c["Zrr"] * r**2)
          - MASS * (v * p - u * q + XG * p * r + YG * q * r - ZG * (p**2 + q**2)))
    kh = (R3 * (c["Kv"] * u * v + c["Kvw"] * v * w)
          + R4 * (c["Kp"] * u * p + c["Kr"] * u * r + c["Kvq"] * v * q + c["Kwp"] * w * p
                  + c["Kwr"] * w * r)
          + R5 * (c["Kpq"] * p * q + c["Kqr"] * q * r)
          + (IY - IZ) * q * r - IXY * p * r - (r**2 - q**2) * IYZ + IXZ * p * q
          - MASS * (YG * (v * p - u * q) - ZG * (u * r - w * p)))
    mh = (R3 * (c["Muw"] * u * w + c["Mvv"] * v**2)
          + R4 * (c["Muq"] * u * q + c["Mvp"] * v * p + c["Mvr"] * v * r)
          + R5 * (c["Mpp"] * p**2 + c["Mpr"] * p * r + c["Mrr"] * r**2)
          + (IZ - IX) * p * r + IXY * q * r - IYZ * p * q - (p**2 - r**2) * IXZ
          + MASS * (XG * (v * p - u * q) - ZG * (w * q - v * r)))
    nh = (R3 * (c["Nv"] * u * v + c["Nvw"] * v * w)
          + R4 * (c["Np"] * u * p + c["Nr"] * u * r + c["Nvq"] * v * q + c["Nwp"] * w * p
                  + c["Nwr"] * w * r)
          + R5 * (c["Npq"] * p * q + c["Nqr"] * q * r)
          + (IX - IY) * p * q + (p**2 - q**2) * IXY + IYZ * p * r - IXZ * q * r
          - MASS * (XG * (u * r - w * p) - YG * (w * q - v * r)))

    n_p = n_rpm * 2 * math.pi / 60
    prop = 0.012 * n_p / u
    xprop = 0.00385 * (abs(prop) * prop - 1)
    ct = 0.008 * L**2 * abs(prop) * prop / 2
    ct1 = 0.008 * L**2 / 2
    eps = -1 + np.sign(n_p) / np.sign(u) * (math.sqrt(ct + 1) - 1) / (math.sqrt(ct1 + 1) - 1)
    t1 = (R3 * (c["Xrdr"] * u * r * dr + (c["Xqds"] * ds + c["Xqdb2"] * dbp + c["Xqdb2"] * dbs) * u * q)
          + R2 * (c["Xvdr"] * u * v * dr + (c["Xwds"] * ds + c["Xwdb2"] * dbs + c["Xwdb2"] * dbp) * u * w
                  + (c["Xdsds"] * ds**2 + c["Xdrdr"] * dr**2) * u**2)
          + R3 * c["Xqdsn"] * u * q * ds * eps
          + R2 * (c["Xwdsn"] * u * w * ds + c["Xdsdsn"] * u**2 * ds**2) * eps
          + R2 * u**2 * xprop)
    t2 = R2 * c["Ydr"] * u**2 * dr
    t3 = (R2 * u**2 * (c["Zds"] * ds + c["Zdb2"] * dbs + c["Zdb2"] * dbp)
          + R3 * c["Zqn"] * u * q * eps + R2 * (c["Zwn"] * u * w + c["Zdsn"] * u**2 * ds) * eps)
    t4 = R4 * c["Kpn"] * u * p * eps + R3 * u**3 * c["Kprop"] + R3 * u**2 * (c["Kdb2"] * dbp + c["Kdb2"] * dbs)
    t5 = (R4 * c["Mqn"] * u * q * eps + R3 * (c["Mwn"] * w * u + c["Mdsn"] * u**2 * ds) * eps
          + R3 * u**2 * (c["Mds"] * ds + c["Mdb2"] * dbp + c["Mdb2"] * dbs))
    t6 = R3 * u**2 * c["Nprop"] + R3 * u**2 * c["Ndr"] * dr

    cy = cz = cm = cn = 0.0
    dx = L / 10
    for i in range(11):
        x = -L / 2 + i * dx
        ucf = math.sqrt((v + x * r) ** 2 + (w - x * q) ** 2) + 1e-6
        d = 0.5 * 0.53 * (v + x * r) ** 2 + 0.6 * 0.53 * (w - x * q) ** 2
        cy += dx * d * (v + x * r) / ucf
        cz += dx * d * (w - x * q) / ucf
        cm += dx * d * (w + x * q) / ucf * x
        cn += dx * d * (v + x * r) / ucf * x
    cf = RHO / 2 * np.array([0, -cy, -cz, 0, -cm, -cn])

    # weight at the CG, buoyancy at CB = CO: body-frame force and moment
    down = np.array([-math.sin(theta), math.cos(theta) * math.sin(phi), math.cos(theta) * math.cos(phi)])
    f_w, f_b = W * down, -B * down
    rest = np.concatenate([f_w + f_b, np.cross([XG, YG, ZG], f_w)])
    return np.array([xh + t1, yh + t2, zh + t3, kh + t4, mh + t5, nh + t6]) + cf + rest


def derivative(t, x, cmd):
    """State x = [nu(6), eta(6), dr, ds, dbp, dbs, n]; cmd = commanded [dr, ds, dbp, dbs, n]."""
    nu, eta, act = x[:6], x[6:12], x[12:]
    nu_dot = M_INV @ forces(nu, eta, *act)
    phi, theta, psi = eta[3:]
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                              math.cos(psi), math.sin(psi))
    rot = np.array([
        [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
        [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
        [-st, ct * sf, ct * cf],
    ])
    p, q, r = nu[3:]
    euler_dot = [p + sf * st / ct * q + cf * st / ct * r, cf * q - sf * r, (sf * q + cf * r) / ct]
    lag = np.array([T_FIN] * 4 + [T_PROP])
    act_dot = (cmd - act) / lag
    return np.concatenate([nu_dot, rot @ nu[:3], euler_dot, act_dot])


def simulate(x0, command, t_end, ts=0.1, rpm_limit=1500.0):
    """Integrate from x0 with ``command(t) -> [dr, ds, dbp, dbs, n]`` held over each ``ts`` segment.

    Returns (t (K,), x (K, 17)) at the segment boundaries.
    """
    n_seg = int(round(t_end / ts))
    out = np.empty((n_seg + 1, 17))
    out[0] = x0
    x = np.array(x0, dtype=float)
    lim = np.array([FIN_LIMIT] * 4 + [rpm_limit])
    for k in range(n_seg):
        cmd = np.clip(np.asarray(command(k * ts), dtype=float), -lim, lim)
        sol = solve_ivp(derivative, (k * ts, (k + 1) * ts), x, method="DOP853", rtol=1e-10,
                        atol=1e-10, args=(cmd,))
        x = sol.y[:, -1]
        out[k + 1] = x
    return np.arange(n_seg + 1) * ts, out
