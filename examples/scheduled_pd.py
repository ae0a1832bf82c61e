"""A user's own controller: a heading PD whose gains are scheduled with the speed (fin force ~ U^2)."""

import numpy as np

from auv_mj.closedloop.families import ControllerFamily, Parameter

U_REF = 1.8288  # m/s: the speed the gains kp, kd are given for


class ScheduledPD(ControllerFamily):
    def parameters(self, plane):
        return [Parameter("kp", 0.0, 10.0), Parameter("kd", 0.0, 20.0)]

    def baseline(self, plane):
        return {"kp": 2.0, "kd": 4.0}

    def build(self, model, params, options, plane):
        scale = (U_REF / model.speed) ** 2
        return PD(params["kp"] * scale, params["kd"] * scale, options.fin_limit_rad)


class PD:
    horizon = 1  # samples of reference preview needed
    n_fallbacks = 0

    def __init__(self, kp, kd, limit):
        self.kp, self.kd, self.limit, self.n_solves = kp, kd, limit, 0

    def reset(self, u_prev):
        self.n_solves = 0

    def solve(self, x, ref):  # x = (v, r, psi), ref[0] = the reference states at t_{k+1}
        self.n_solves += 1
        u = -(self.kp * (ref[0][2] - x[2]) - self.kd * x[1])  # a positive rudder turns to port
        return np.array([np.clip(u, -self.limit, self.limit)])
