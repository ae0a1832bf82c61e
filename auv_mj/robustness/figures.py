"""The figures of a robustness report: ``figures/<study>_boxes.png`` and
``figures/<study>_worst.png``."""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from auv_mj.robustness.config import RobustnessConfig, Study
from auv_mj.robustness.summary import UNPERTURBED, group_records, none_as_inf
from auv_mj.robustness.tables import scenario_text

PALETTE = ("#D55E00", "#0072B2", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#8C564B",
           "#7F7F7F", "#BCBD22", "#17BECF", "#393B79")


def file_name(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.\-]+", "_", text).strip("_") or "study"


def _color(i: int) -> str:
    return PALETTE[i % len(PALETTE)]


def plot_boxes(cfg: RobustnessConfig, study: Study, records: Sequence[Mapping[str, Any]],
               path: Path) -> Path:
    """Box plots per condition (x) and controller (colour): fitness, then IAE and IAVU per loop."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    by = group_records(records)
    planes = study.scenario.planes
    panels = [("fitness", None, None)] + [(f"{p} {m}" if len(planes) > 1 else m, p, m)
                                          for p in planes for m in ("IAE", "IAVU")]
    conds = cfg.conditions
    names = study.controller_names
    nc = len(names)
    fig = Figure(figsize=(min(24.0, max(8.0, 0.35 * len(conds) * (nc + 1) + 2.0)),
                          2.8 * len(panels)))
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(panels), 1, squeeze=False, sharex=True)[:, 0]
    width = 0.8 / max(1, nc)
    for ax, (label, plane, metric) in zip(axes, panels, strict=True):
        positive = True
        for j, c in enumerate(names):
            data, pos = [], []
            for k, cond in enumerate(conds):
                recs = by.get((study.name, c, cond), [])
                if plane is None:
                    vals = [none_as_inf(r["fitness"]) for r in recs]
                else:
                    vals = [none_as_inf(None if r["diverged"] else r["metrics"][plane][metric])
                            for r in recs]
                vals = [v for v in vals if math.isfinite(v)]
                if not vals:
                    continue
                positive &= min(vals) > 0
                data.append(vals)
                pos.append(k - 0.4 + width * (j + 0.5))
            if not data:
                continue
            bp = ax.boxplot(data, positions=pos, widths=width * 0.85, whis=(5, 95),
                            patch_artist=True, manage_ticks=False, showfliers=True,
                            flierprops={"markersize": 2.5, "markeredgecolor": _color(j)})
            for box in bp["boxes"]:
                box.set_facecolor(_color(j))
                box.set_alpha(0.55)
                box.set_edgecolor(_color(j))
            for part in ("medians", "whiskers", "caps"):
                for line in bp[part]:
                    line.set_color("black" if part == "medians" else _color(j))
        if positive:
            ax.set_yscale("log")
        ax.set_ylabel(label)
        ax.grid(True, axis="y", alpha=0.3)
        for k in range(1, len(conds)):
            ax.axvline(k - 0.5, color="0.85", lw=0.8)
    axes[-1].set_xticks(range(len(conds)))
    axes[-1].set_xticklabels(conds, rotation=30, ha="right")
    axes[0].legend(handles=[Patch(facecolor=_color(j), alpha=0.55, label=c)
                            for j, c in enumerate(names)], fontsize=8, loc="upper left",
                   ncol=min(4, nc))
    axes[0].set_title(f"{cfg.name} / {study.name}: {scenario_text(study)} (whiskers 5-95 %)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


ROLE_STYLE = {"linear": ("0.5", ":"), "nominal": ("#0072B2", "-"), "median": ("#009E73", "-"),
              "worst_iae": ("#CC79A7", "-"), "worst": ("#D55E00", "-")}
ROLE_LABEL = {"worst": "worst fitness", "worst_iae": "worst IAE"}


def plot_worst(cfg: RobustnessConfig, study: Study, reruns: Mapping[str, Any], path: Path) -> Path:
    """Per controller (column): output vs reference and fin command of its linear, nominal,
    median, worst-fitness and worst-IAE perturbed runs."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    planes = study.scenario.planes
    names = study.controller_names
    fig = Figure(figsize=(4.2 * len(names), 2.8 * 2 * len(planes)))
    FigureCanvasAgg(fig)
    axes = fig.subplots(2 * len(planes), len(names), squeeze=False, sharex="col")
    for j, c in enumerate(names):
        roles = reruns.get(c, {})
        for i, plane in enumerate(planes):
            ax_y, ax_u = axes[2 * i, j], axes[2 * i + 1, j]
            ref_drawn = False
            order = sorted(roles, key=lambda r: list(ROLE_STYLE).index(r) if r in ROLE_STYLE
                           else -1, reverse=True)  # the worst first, underneath
            for role in order:
                ep, ref = roles[role]
                lp = ep.loops[plane]
                color, style = ROLE_STYLE.get(role, ("k", "-"))
                if not ref_drawn:
                    ax_y.plot(ep.t, lp.reference, "k--", lw=1.0, label="reference")
                    ref_drawn = True
                label = (role if role in UNPERTURBED else
                         f"{ROLE_LABEL.get(role, role)}: {ref['condition']} #{ref['index']}")
                if ep.diverged:
                    label += " (diverged)"
                lw = 0.9 if role.startswith("worst") else 1.3
                ax_y.plot(ep.t, lp.output, style, color=color, lw=lw, label=label)
                ax_u.plot(ep.t, np.degrees(lp.command), style, color=color, lw=lw * 0.8)
            unit = "deg" if plane == "steering" else "m"
            ax_y.set_ylabel(f"{'heading' if plane == 'steering' else 'depth'} ({unit})")
            ax_u.set_ylabel("rudder (deg)" if plane == "steering" else "stern planes (deg)")
            if plane == "diving":
                ax_y.invert_yaxis()
            lim = math.degrees(cfg.mpc.fin_limit_rad)
            for v in (-lim, lim):
                ax_u.axhline(v, color="0.7", lw=0.8, ls="--")
            for ax in (ax_y, ax_u):
                ax.grid(True, alpha=0.3)
            if i == 0:
                ax_y.set_title(c, fontsize=10)
                ax_y.legend(fontsize=7, loc="best")
        axes[-1, j].set_xlabel("time (s)")
    fig.suptitle(f"{cfg.name} / {study.name}: linear, nominal, median and worst perturbed runs "
                 f"(worst by fitness and by IAE)", fontsize=11)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path
