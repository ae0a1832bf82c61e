"""The linear heading episode in do-mpc (optional: measured only if ``do_mpc`` is installed).

The same closed loop as ``run_episode(heading, baseline, plant=linear)``: the discrete steering
model (Ts = 0.1 s, 5 m/s) as do-mpc's discrete model and as the plant, the baseline Q, R and
Np = 10, rudder bounds +-20 deg, the previewed reference as a time-varying parameter, 300 samples.
do-mpc's objective ``sum_{k=0..N-1} lterm(x_k, u_k) + mterm(x_N)`` with ``lterm = (x - r)'Q(x - r)
+ u'Ru`` and ``mterm = (x_N - r_N)'Q(x_N - r_N)`` is the MPC's cost plus the constant stage-0 state
term, so both solve the same QP (do-mpc with its default NLP solver, IPOPT, through CasADi).
"""

from __future__ import annotations

import contextlib
import io
import time
import warnings
from typing import Any

import numpy as np

from auv_mj.bench.common import LINEAR
from auv_mj.closedloop import baseline_controller, run_episode
from auv_mj.closedloop.episode import mpc_model
from auv_mj.scenarios import Scenario


def dompc_episode(scenario: Scenario) -> dict[str, Any] | None:
    """Wall time (s) of the episode in do-mpc (set-up included) and the largest difference of its
    rudder commands from auv_mj's (rad); None if do-mpc is not installed."""
    with warnings.catch_warnings():  # do-mpc warns about its optional features on import
        warnings.simplefilter("ignore")
        try:
            import casadi
            import do_mpc
        except ImportError:
            return None
        return _episode(scenario, casadi, do_mpc)


def _episode(scenario: Scenario, casadi: Any, do_mpc: Any) -> dict[str, Any]:
    plane = "steering"
    gains = baseline_controller(scenario).gains[plane]
    model_lin = mpc_model(plane, scenario.speed, "analytic", scenario.ts)
    ad, bd = np.asarray(model_lin.Ad), np.asarray(model_lin.Bd).reshape(-1, 1)
    nx, n = ad.shape[0], gains.horizon
    lim = float(np.radians(20.0))
    t_ref = np.arange(scenario.n_steps + n + 2) * scenario.ts
    ref = scenario.loop(plane).reference_states(t_ref)
    q, r = np.diag(gains.q), float(gains.r[0])

    t0 = time.perf_counter()
    model = do_mpc.model.Model("discrete")
    x = model.set_variable("_x", "x", (nx, 1))
    u = model.set_variable("_u", "u", (1, 1))
    xr = model.set_variable("_tvp", "xr", (nx, 1))
    model.set_rhs("x", casadi.DM(ad) @ x + casadi.DM(bd) @ u)
    model.setup()
    mpc = do_mpc.controller.MPC(model)
    mpc.settings.n_horizon = n
    mpc.settings.t_step = scenario.ts
    mpc.settings.store_full_solution = False
    mpc.settings.supress_ipopt_output()
    err = x - xr
    mpc.set_objective(lterm=err.T @ casadi.DM(q) @ err + r * u**2,
                      mterm=err.T @ casadi.DM(q) @ err)
    mpc.set_rterm(u=0.0)
    mpc.bounds["lower", "_u", "u"] = -lim
    mpc.bounds["upper", "_u", "u"] = lim
    tvp = mpc.get_tvp_template()
    state = {"k": 0}

    def tvp_fun(_t: float) -> Any:
        for j in range(n + 1):  # stage j of the horizon sees x_ref(t_{k+j})
            tvp["_tvp", j, "xr"] = ref[state["k"] + j]
        return tvp

    mpc.set_tvp_fun(tvp_fun)
    with contextlib.redirect_stdout(io.StringIO()):
        mpc.setup()
    xk = np.asarray(scenario.initial_states()[plane], dtype=float).reshape(-1, 1)
    mpc.x0 = xk
    mpc.set_initial_guess()
    cmd = np.empty(scenario.n_steps)
    with contextlib.redirect_stdout(io.StringIO()):
        for k in range(scenario.n_steps):
            state["k"] = k
            uk = mpc.make_step(xk)
            cmd[k] = float(uk[0, 0])
            xk = ad @ xk + bd * cmd[k]
    seconds = time.perf_counter() - t0
    ours = run_episode(scenario, plant=LINEAR).loops[plane].command
    return {"seconds": seconds, "max_abs_command_diff_rad": float(np.abs(cmd - ours).max()),
            "do_mpc": do_mpc.__version__, "casadi": casadi.__version__}
