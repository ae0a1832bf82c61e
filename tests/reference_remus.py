"""An independent implementation of MSS ``remus100.m`` (commit 6bca794), for verification only.

Written from the MATLAB file and its helpers without importing anything from ``auv_mj``: the same
function structure as the source (spheroid, imlay61 + m2c with the zeroed entries, Dmtrx,
forceLiftDrag/coeffLiftDrag, crossFlowDrag with cylinderDrag, gRvect, eulerang), full 6x6
matrices, the 12-state Euler-angle model ``xdot = [Dnu_c + M \\ (...); J(eta) nu]`` (the plant
integrates a quaternion), integrated with classical RK4 at 5 ms segment by segment with
zero-order-hold commands.
"""

from __future__ import annotations

import math

import numpy as np

CD_DATA = np.array([
    [10211.0405297256, 1.20769], [15543.5423211490, 1.20369], [24434.8681540938, 1.20823],
    [35719.8807222993, 1.21060], [60880.7508493947, 1.21093], [86174.7436190610, 1.20901],
    [118086.431856986, 1.21134], [149262.255516420, 1.21148], [214708.876786124, 1.21171],
    [230940.445891927, 1.20109], [271581.385758833, 1.16918], [297098.185911873, 1.11163],
    [325252.018159382, 1.00926], [361942.848517458, 0.89411], [409798.156149477, 0.70855],
    [475302.392082697, 0.53155], [524734.960427919, 0.40785], [578921.928291835, 0.32683],
    [638292.879987135, 0.28422], [744046.366191920, 0.29711], [853237.628592033, 0.32280],
    [1068685.70450627, 0.38909], [1393381.37138896, 0.47033], [1831850.38455424, 0.53878],
    [2258395.50114555, 0.58372], [2899011.91287642, 0.62868], [3663279.03082383, 0.64803],
    [4937305.49552761, 0.67808]])
KAPPA_SUB = np.array([[2, 0.58], [5, 0.62], [10, 0.68], [20, 0.74], [40, 0.82], [50, 0.87],
                      [100, 0.98]])
KAPPA_SUP = np.array([[2, 0.80], [5, 0.80], [10, 0.82], [20, 0.90], [40, 0.98], [50, 0.99],
                      [100, 1.00]])


def smtrx(a):
    return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]], dtype=float)


def hmtrx(r):
    h = np.eye(6)
    h[0:3, 3:6] = smtrx(r).T
    return h


def spheroid(a, b, nu2, r_bg):
    rho = 1025.0
    m = 4 / 3 * math.pi * rho * a * b**2
    ix = 2 / 5 * m * b**2
    iy = 1 / 5 * m * (a**2 + b**2)
    ig = np.diag([ix, iy, iy])
    mrb_cg = np.diag([m, m, m, ix, iy, iy])
    crb_cg = np.zeros((6, 6))
    crb_cg[0:3, 0:3] = m * smtrx(nu2)
    crb_cg[3:6, 3:6] = -smtrx(ig @ nu2)
    h = hmtrx(r_bg)
    return h.T @ mrb_cg @ h, h.T @ crb_cg @ h


def m2c(mm, nu):
    mm = 0.5 * (mm + mm.T)
    m11, m12, m22 = mm[0:3, 0:3], mm[0:3, 3:6], mm[3:6, 3:6]
    nu1, nu2 = nu[0:3], nu[3:6]
    d1 = m11 @ nu1 + m12 @ nu2
    d2 = m12.T @ nu1 + m22 @ nu2
    c = np.zeros((6, 6))
    c[0:3, 3:6] = -smtrx(d1)
    c[3:6, 0:3] = -smtrx(d1)
    c[3:6, 3:6] = -smtrx(d2)
    return c


def imlay61(a, b, nu, r44):
    rho = 1026.0
    m = 4 / 3 * math.pi * rho * a * b**2
    ix = 2 / 5 * m * b**2
    iy = 1 / 5 * m * (a**2 + b**2)
    e = math.sqrt(1 - (b / a) ** 2)
    alpha_0 = (2 * (1 - e**2) / e**3) * (0.5 * math.log((1 + e) / (1 - e)) - e)
    beta_0 = 1 / e**2 - (1 - e**2) / (2 * e**3) * math.log((1 + e) / (1 - e))
    k1 = alpha_0 / (2 - alpha_0)
    k2 = beta_0 / (2 - beta_0)
    kp = e**4 * (beta_0 - alpha_0) / ((2 - e**2) * (2 * e**2 - (2 - e**2) * (beta_0 - alpha_0)))
    ma = np.diag([m * k1, m * k2, m * k2, r44 * ix, kp * iy, kp * iy])
    return ma, m2c(ma, nu)


def dmtrx(t126, zeta45, mrb, ma, w, r_bg, r_bb):
    mm = mrb + ma
    t1, t2, t6 = t126
    t3 = t2
    w4 = math.sqrt(w * (r_bg[2] - r_bb[2]) / mm[3, 3])
    w5 = math.sqrt(w * (r_bg[2] - r_bb[2]) / mm[4, 4])
    return np.diag([mm[0, 0] / t1, mm[1, 1] / t2, mm[2, 2] / t3, mm[3, 3] * 2 * zeta45[0] * w4,
                    mm[4, 4] * 2 * zeta45[1] * w5, mm[5, 5] / t6])


def coeff_lift_drag(b, s, cd_0, alpha):
    e = 0.3
    ar = b**2 / s
    cl_alpha = math.pi * ar / (1 + math.sqrt(1 + (ar / 2) ** 2))
    cl = cl_alpha * alpha
    return cl, cd_0 + cl**2 / (math.pi * e * ar)


def force_lift_drag(b, s, cd_0, alpha, u_r):
    rho = 1026.0
    cl, cd = coeff_lift_drag(b, s, cd_0, alpha)
    f_drag = 0.5 * rho * u_r**2 * s * cd
    f_lift = 0.5 * rho * u_r**2 * s * cl
    return np.array([math.cos(alpha) * (-f_drag) - math.sin(alpha) * (-f_lift), 0,
                     math.sin(alpha) * (-f_drag) + math.cos(alpha) * (-f_lift), 0, 0, 0])


def cylinder_drag(length, breadth, nu_r):
    re = math.hypot(nu_r[1], nu_r[2]) * length * 1e6
    cd = float(np.interp(re, CD_DATA[:, 0], CD_DATA[:, 1]))
    table = KAPPA_SUB if re < 2e5 else KAPPA_SUP
    return cd * float(np.interp(length / breadth, table[:, 0], table[:, 1]))


def cross_flow_drag(length, breadth, draft, nu_r):
    rho = 1025.0
    dx = length / 20
    cd_2d = cylinder_drag(length, breadth, nu_r)
    yh = zh = mh = nh = 0.0
    for k in range(21):
        x_l = -length / 2 + k * dx
        u_h = abs(nu_r[1] + x_l * nu_r[5]) * (nu_r[1] + x_l * nu_r[5])
        u_v = abs(nu_r[2] + x_l * nu_r[4]) * (nu_r[2] + x_l * nu_r[4])
        yh -= 0.5 * rho * draft * cd_2d * u_h * dx
        zh -= 0.5 * rho * draft * cd_2d * u_v * dx
        mh -= 0.5 * rho * draft * cd_2d * x_l * u_v * dx
        nh -= 0.5 * rho * draft * cd_2d * x_l * u_h * dx
    return np.array([0, yh, zh, 0, mh, nh])


def g_r_vect(w, b, r, r_bg, r_bb):
    return np.array([
        -(w - b) * r[2, 0],
        -(w - b) * r[2, 1],
        -(w - b) * r[2, 2],
        -(r_bg[1] * w - r_bb[1] * b) * r[2, 2] + (r_bg[2] * w - r_bb[2] * b) * r[2, 1],
        -(r_bg[2] * w - r_bb[2] * b) * r[2, 0] + (r_bg[0] * w - r_bb[0] * b) * r[2, 2],
        -(r_bg[0] * w - r_bb[0] * b) * r[2, 1] + (r_bg[1] * w - r_bb[1] * b) * r[2, 0]])


def rzyx(phi, theta, psi):
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                              math.cos(psi), math.sin(psi))
    return np.array([
        [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
        [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
        [-st, ct * sf, ct * cf]])


def tzyx(phi, theta):
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    return np.array([[1, sf * st / ct, cf * st / ct], [0, cf, -sf], [0, sf / ct, cf / ct]])


def gravity(mu):
    return 9.7803253359 * (1 + 0.001931850400 * math.sin(mu) ** 2) / math.sqrt(
        1 - 0.006694384442 * math.sin(mu) ** 2)


def remus100(x, ui, vc=0.0, beta_vc=0.0, w_c=0.0):
    """xdot (12,) of remus100.m for x = [u v w p q r x y z phi theta psi], ui = [dr, ds, rpm]."""
    g_mu = gravity(math.radians(63.446827))
    rho = 1026.0
    nu = np.asarray(x[0:6], dtype=float)
    psi = x[11]
    delta_max = math.radians(20)
    delta_r = min(max(ui[0], -delta_max), delta_max)
    delta_s = min(max(ui[1], -delta_max), delta_max)
    n = min(max(ui[2], -1525.0), 1525.0) / 60
    u_c = vc * math.cos(beta_vc - psi)
    v_c = vc * math.sin(beta_vc - psi)
    nu_c = np.array([u_c, v_c, w_c, 0, 0, 0])
    dnu_c = np.array([nu[5] * v_c, -nu[5] * u_c, 0, 0, 0, 0])
    nu_r = nu - nu_c
    alpha = math.atan2(nu_r[2], nu_r[0])
    u_rel = math.sqrt(nu_r[0] ** 2 + nu_r[1] ** 2 + nu_r[2] ** 2)
    speed = math.sqrt(nu[0] ** 2 + nu[1] ** 2 + nu[2] ** 2)
    l_auv, d_auv = 1.6, 0.19
    s = 0.7 * l_auv * d_auv
    a = 1.0096 * l_auv / 2
    b = 1.0096 * d_auv / 2
    r44 = 0.3
    r_bg = np.array([0, 0, 0.02])
    r_bb = np.array([0, 0, 0.0])
    cd_0 = 0.42 * math.pi * b**2 / s
    d_prop, t_prop = 0.14, 0.1
    va = 0.944 * speed
    ja_max = 0.6632
    kt_0, kq_0, kt_max, kq_max = 0.4566, 0.0700, 0.1798, 0.0312
    if n > 0:
        x_prop = rho * d_prop**4 * (kt_0 * abs(n) * n + (kt_max - kt_0) / ja_max * (va / d_prop) * abs(n))
        k_prop = rho * d_prop**5 * (kq_0 * abs(n) * n + (kq_max - kq_0) / ja_max * (va / d_prop) * abs(n))
    else:
        x_prop = rho * d_prop**4 * kt_0 * abs(n) * n
        k_prop = rho * d_prop**5 * kq_0 * abs(n) * n
    s_fin = 0.00665
    cl_delta_r, a_r, x_r = 0.5, 2 * s_fin, -a
    cl_delta_s, a_s, x_s = 0.7, 2 * s_fin, -a
    t1, t2, zeta4, zeta5, t6 = 20.0, 20.0, 0.3, 0.8, 1.0
    mrb, crb = spheroid(a, b, nu[3:6], r_bg)
    ma, ca = imlay61(a, b, nu_r, r44)
    for i, j in ((4, 2), (2, 4), (4, 0), (0, 4), (5, 0), (0, 5), (5, 1), (1, 5)):
        ca[i, j] = 0.0
    mm = mrb + ma
    c = crb + ca
    w = mrb[0, 0] * g_mu
    bb = w
    d = dmtrx((t1, t2, t6), (zeta4, zeta5), mrb, ma, w, r_bg, r_bb)
    u_g = math.sqrt(max(nu[0] ** 1 + nu[1] ** 2, 0.0))
    d[0, 0] = d[0, 0] * math.exp(-3 * u_g)
    tau_liftdrag = force_lift_drag(d_auv, s, cd_0, alpha, u_rel)
    tau_crossflow = cross_flow_drag(l_auv, d_auv, d_auv, nu_r)
    r = rzyx(x[9], x[10], x[11])
    j = np.zeros((6, 6))
    j[0:3, 0:3] = r
    j[3:6, 3:6] = tzyx(x[9], x[10])
    g = g_r_vect(w, bb, r, r_bg, r_bb)
    u_rh = math.sqrt(nu_r[0] ** 2 + nu_r[1] ** 2)
    u_rv = math.sqrt(nu_r[0] ** 2 + nu_r[2] ** 2)
    x_r_drag = -0.5 * rho * u_rh**2 * a_r * cl_delta_r * delta_r**2
    x_s_drag = -0.5 * rho * u_rv**2 * a_s * cl_delta_s * delta_s**2
    y_r = -0.5 * rho * u_rh**2 * a_r * cl_delta_r * delta_r
    z_s = -0.5 * rho * u_rv**2 * a_s * cl_delta_s * delta_s
    tau = np.array([(1 - t_prop) * x_prop + x_r_drag + x_s_drag, y_r, z_s, k_prop / 10,
                    -x_s * z_s, x_r * y_r])
    rhs = tau + tau_liftdrag + tau_crossflow - c @ nu_r - d @ nu_r - g
    return np.concatenate([dnu_c + np.linalg.solve(mm, rhs), j @ nu])


def rk4(f, x, h, n):
    """``n`` classical fourth-order Runge-Kutta steps of ``h`` from ``x``."""
    for _ in range(n):
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        x = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x


def simulate(x0, command, t_end, ts=0.1, current_ned=(0.0, 0.0, 0.0), substeps=20):
    """Integrate from ``x0`` (12,) with ``command(t) -> [dr, ds, rpm]`` held over each ``ts``.

    ``current_ned`` (VN, VE, VD) m/s becomes the file's (Vc, betaVc, w_c). Classical RK4 at
    ``ts / substeps`` (5 ms by default, a tenth of the plant's step): the file's cross-flow
    coefficient jumps at Re = 2e5 (kappa, ``cylinderDrag.m``), where an adaptive integrator at a
    tight tolerance can stall on a motion that slides along the jump. Returns (t, x (K, 15)) with
    the saturated commands appended as the actual actuators (the file has no lags).
    """
    vn, ve, vd = current_ned
    vc, beta = math.hypot(vn, ve), math.atan2(ve, vn)
    n = int(round(t_end / ts))
    t_out = np.arange(n + 1) * ts
    x = np.asarray(x0, dtype=float).copy()
    states = np.empty((n + 1, 15))
    lim = np.array([math.radians(20), math.radians(20), 1525.0])
    states[0] = np.concatenate([x, np.clip(np.asarray(command(0.0), dtype=float), -lim, lim)])
    for k in range(n):
        ui = np.asarray(command(k * ts), dtype=float)
        x = rk4(lambda y, ui=ui: remus100(y, ui, vc, beta, vd), x, ts / substeps, substeps)
        states[k + 1] = np.concatenate([x, np.clip(ui, -lim, lim)])
    return t_out, states
