"""Re-running a robustness study's representative runs (for the figures and the recording), and
the Rerun recording of the median and worst runs."""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from auv_mj.closedloop import EpisodeResult
from auv_mj.perturbations import evaluate_pairs
from auv_mj.robustness.config import RobustnessConfig
from auv_mj.robustness.summary import UNPERTURBED, none_as_inf


def rerun_selected(cfg: RobustnessConfig, summary: Mapping[str, Any]
                   ) -> dict[str, dict[str, dict[str, tuple[EpisodeResult, Mapping]]]]:
    """Per study and controller: the linear, nominal, median and worst perturbed episodes
    (``{study: {controller: {role: (episode, run_ref)}}}``), re-run as one batch per study."""
    out: dict[str, Any] = {}
    samples_cache: dict[str, list] = {}

    def sample(cond: str, index: int):
        if cond not in samples_cache:
            samples_cache[cond] = cfg.plant_set(cond)
        return samples_cache[cond][index]

    for study in cfg.studies:
        s = summary[study.name]
        wanted = []
        for nc in study.controllers:
            roles = {}
            for cond in UNPERTURBED:
                if cond in cfg.conditions:
                    st = s["stats"][nc.name][cond]
                    roles[cond] = {"condition": cond, "index": 0, "fitness": st["fitness"]["median"]}
            pooled = s["pooled_perturbed"].get(nc.name)
            if pooled:
                roles["median"] = pooled["median_run"]
                roles["worst"] = pooled["worst_run"]
                roles["worst_iae"] = pooled["worst_iae_run"]
            for role, ref in roles.items():
                wanted.append((nc, role, ref))
        pairs = [(nc.controller, sample(ref["condition"], ref["index"])) for nc, _, ref in wanted]
        eps = evaluate_pairs(study.scenario, pairs, mpc=cfg.mpc, weights=study.weights)
        res: dict[str, dict[str, Any]] = defaultdict(dict)
        for (nc, role, ref), ep in zip(wanted, eps, strict=True):
            res[nc.name][role] = (ep, ref)
        out[study.name] = dict(res)
    return out


def rerun_mismatches(reruns: Mapping[str, Any]) -> list[str]:
    bad = []
    for study, per in reruns.items():
        for ctrl, roles in per.items():
            for role, (ep, ref) in roles.items():
                f = none_as_inf(ref.get("fitness"))
                if not math.isclose(ep.fitness, f, rel_tol=1e-9, abs_tol=1e-9):
                    bad.append(f"{study}/{ctrl}/{role}: recorded {f}, re-run {ep.fitness}")
    return bad


def write_recording(root: Path, cfg: RobustnessConfig, reruns: Mapping[str, Any]) -> str | None:
    from auv_mj.record import record

    eps, names = [], []
    for study in cfg.studies:
        for c in study.controller_names:
            seen = set()
            for role in ("median", "worst", "worst_iae"):
                got = reruns.get(study.name, {}).get(c, {}).get(role)
                if got is None:
                    continue
                ep, ref = got
                if (ref["condition"], ref["index"]) in seen:
                    continue  # the worst IAE run is also the worst-fitness run
                seen.add((ref["condition"], ref["index"]))
                eps.append(ep)
                names.append(f"{study.name}_{c}_{role}_{ref['condition']}_{ref['index']}")
    if not eps:  # no perturbed condition: record the nominal runs
        for study in cfg.studies:
            for c in study.controller_names:
                got = reruns.get(study.name, {}).get(c, {}).get("nominal")
                if got is not None:
                    eps.append(got[0])
                    names.append(f"{study.name}_{c}_nominal")
    if not eps:
        return None
    path = record(root / "recording.rrd", episodes=eps, names=names,
                  recording_id=f"auv_mj:robustness:{cfg.name}")
    return str(path)
