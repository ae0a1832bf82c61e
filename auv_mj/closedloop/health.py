"""Where an episode on the linear plant leaves the range the MuJoCo plant's health checks allow.

The MuJoCo plant stops a run as diverged when the pitch exceeds ``max_pitch_deg`` or the speed a
sane bound (10 x surge speed + 10 m/s, see :mod:`auv_mj.closedloop.adapters`). The linear plant is
the paper's setting, and a tuner on it must see exactly the paper's fitness: the protocol's depth
search box holds controllers that drive the linear model at 5 m/s far beyond 80 deg of pitch, so
stopping those runs would change the tuned results of the protocol. Instead the same
bounds give a *warning* (:func:`implausible`): ``auv-mj evaluate`` reports such a run as
"implausible" rather than "ok", with the first time and the bound that was crossed, and its JSON
carries the warning; the fitness is unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from auv_mj.closedloop.episode import EpisodeResult
from auv_mj.closedloop.options import PlantOptions


def speed_bound(surge_speed: float) -> float:
    """The MuJoCo plant's sane bound on the body speed, m/s."""
    return 10.0 * surge_speed + 10.0


def implausible(ep: EpisodeResult, plant: PlantOptions, surge_speed: float) -> str | None:
    """The first health bound a linear-plant episode crosses (``"pitch beyond 80 deg at t =
    12.3 s"``), or None (also for MuJoCo episodes: their checks stop the run instead)."""
    if ep.plant != "linear" or ep.diverged:
        return None
    first: tuple[float, str] | None = None
    max_pitch = math.radians(plant.max_pitch_deg)
    for plane, lp in ep.loops.items():
        x = np.asarray(lp.states)
        if not x.size:
            continue
        checks = [(np.abs(x[:, 0]) > speed_bound(surge_speed),
                   f"{'sway' if plane == 'steering' else 'heave'} speed beyond "
                   f"{speed_bound(surge_speed):g} m/s")]
        if plane == "diving":
            checks.append((np.abs(x[:, 2]) > max_pitch, f"pitch beyond {plant.max_pitch_deg:g} deg"))
        for mask, what in checks:
            hit = np.flatnonzero(mask)
            if hit.size and (first is None or ep.t[hit[0]] < first[0]):
                first = (float(ep.t[hit[0]]), what)
    if first is None:
        return None
    return f"{first[1]} at t = {first[0]:.1f} s"
