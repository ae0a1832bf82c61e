"""What the figures say: titles, labels and legends (matplotlib text objects), the fitted y-range,
identical controllers named; no pixel tests."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_mj.closedloop import Controller, PlantOptions, baseline_controller, run_episodes
from auv_mj.report.figures import convergence_figure
from auv_mj.report.responses import BASELINE, responses_figure, runs_phrase
from auv_mj.scenarios import preset


def _run(alg: str, i: int, best: list[float]) -> dict:
    history = [{"nit": k, "nfev_so_far": 10 * (k + 1), "best_so_far": b, "complete": True}
               for k, b in enumerate(best)]
    return {"algorithm": alg, "run": i, "seed": i, "best_fitness": min(best),
            "nfev": 10 * len(best), "history": history}


def _texts(ax) -> list[str]:
    legend = ax.get_legend()
    return [] if legend is None else [t.get_text() for t in legend.get_texts()]


def test_convergence_y_range_fits_the_means_not_an_outlier_band():
    # three runs of "a" with one outlier: the t-band's upper edge reaches far above every mean
    runs = [_run("a", 0, [10.0, 5.0, 2.0]), _run("a", 1, [11.0, 6.0, 3.0]),
            _run("a", 2, [5000.0, 4000.0, 3000.0]), _run("b", 0, [8.0, 4.0, 1.0]),
            _run("b", 1, [9.0, 4.5, 1.5])]
    fig = convergence_figure(runs, title="study: convergence (scenario heading, population 4)")
    ax = fig.axes[0]
    lo, hi = ax.get_ylim()
    means_a = [(10 + 11 + 5000) / 3, (5 + 6 + 4000) / 3, (2 + 3 + 3000) / 3]
    means_b = [8.5, 4.25, 1.25]
    assert lo < min(means_b) and hi > max(means_a)  # every mean is inside
    assert hi < 2 * max(means_a)  # the upper band edge (t over 3 runs: ~ 10^4) is not
    assert "lower is better" in ax.get_ylabel()
    assert ax.get_title() == "study: convergence (scenario heading, population 4)"
    assert _texts(ax) == ["a (n = 3)", "b (n = 2)"]
    # a linear axis is fitted the same way, with a 5 % margin
    lo, hi = convergence_figure(runs, log_y=False).axes[0].get_ylim()
    assert max(means_a) < hi < 2 * max(means_a)


@pytest.fixture(scope="module")
def episodes():
    """The non-optimised MPC and three 'algorithms' on the MuJoCo plant, BKA = IBKA."""
    sc = dataclasses.replace(preset("heading"), duration=4.0)
    base = baseline_controller(sc, "mpc")
    gains = base.to_dict()["steering"]
    tuned = Controller.from_dict({"steering": {**gains, "r": [0.05]}})
    other = Controller.from_dict({"steering": {**gains, "r": [2.0]}})
    eps = run_episodes(sc, [base, tuned, tuned, other],
                       plant=PlantOptions(kind="mujoco", rpm_limit=4500))
    return dict(zip([BASELINE, "ibka", "bka", "pso"], eps, strict=True))


def test_responses_figure_says_what_it_shows(episodes):
    spread = {"ibka": [episodes["ibka"], episodes["pso"]], "bka": [episodes["bka"]],
              "pso": [episodes["pso"]]}
    fig = responses_figure("study (mujoco plant, scenario heading, 2 m/s)", episodes,
                           math.radians(20.0), n_runs={"ibka": 5, "bka": 5, "pso": 5},
                           spread=spread)
    title = fig.get_suptitle()
    assert "best of 5 runs" in title and "non-optimised MPC" in title and "study" in title
    ax_y, ax_e, ax_u, ax_s = fig.axes  # one loop: four rows
    assert _texts(ax_y) == ["reference", BASELINE, "IBKA", "BKA (= IBKA)", "PSO"]
    bka = [ln for ln in ax_y.get_lines() if ln.get_label() == "BKA (= IBKA)"]
    assert bka and bka[0].get_linestyle() == "--"  # dashed over the IBKA curve it repeats
    assert [ln.get_linestyle() for ln in ax_y.get_lines() if ln.get_label() == "IBKA"] == ["-"]
    # fin panel: command, applied and the actual fin (MuJoCo) labelled, the limits drawn at +-20
    assert _texts(ax_u) == ["MPC command", "applied", "actual fin", "fin limits \u00b120 deg"]
    levels = sorted(ln.get_ydata()[0] for ln in ax_u.get_lines() if ln.get_linestyle() == "--"
                    and ln.get_color() == "0.3")
    assert levels == [-20.0, 20.0]
    assert "command" in ax_u.get_title() and "actual" in ax_u.get_title()
    assert "rudder" in ax_u.get_ylabel() and "(deg)" in ax_u.get_ylabel()
    # spread: a band per algorithm over its runs' best controllers, named with the run count
    assert "spread" in ax_s.get_title()
    assert _texts(ax_s) == ["IBKA (2 runs)", "BKA (1 run)", "PSO (1 run)"]
    band = ax_s.collections[0].get_paths()[0].vertices[:, 1]
    outs = np.array([episodes["ibka"].loops["steering"].output,
                     episodes["pso"].loops["steering"].output])
    assert band.min() == pytest.approx(outs.min()) and band.max() == pytest.approx(outs.max())
    assert ax_s.get_xlabel() == "time (s)"


def test_runs_phrase():
    assert runs_phrase({"a": 30, "b": 30}) == "best of 30 runs"
    assert runs_phrase({"a": 5, "b": 30}) == "best of 5-30 runs"
    assert runs_phrase({"a": 1}) == "best of 1 run"
    assert runs_phrase({}) == "best run"


def test_convergence_names_and_dashes_an_algorithm_repeating_another():
    runs = [_run("ibka", 0, [10.0, 5.0]), _run("ibka", 1, [9.0, 4.0]),
            _run("bka", 0, [10.0, 5.0]), _run("bka", 1, [9.0, 4.0]), _run("pso", 0, [8.0, 6.0])]
    ax = convergence_figure(runs).axes[0]
    assert _texts(ax) == ["IBKA (n = 2)", "BKA (= IBKA, n = 2)", "PSO (n = 1)"]
    styles = {ln.get_label(): (ln.get_linestyle(), ln.get_zorder()) for ln in ax.get_lines()}
    assert styles["BKA (= IBKA, n = 2)"][0] == "--" and styles["IBKA (n = 2)"][0] == "-"
    assert styles["BKA (= IBKA, n = 2)"][1] > styles["IBKA (n = 2)"][1]  # drawn on top
