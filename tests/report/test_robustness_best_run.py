"""The winner's curse statement of the robustness findings (robustness.statements.best_run_ranks):
the run with the best tuning fitness and its rank among its group's runs per condition, checked
on a hand-made summary whose ranks are known."""

from __future__ import annotations

from pathlib import Path

from auv_mj.robustness.statements import best_run_ranks, robustness_findings


def _study(medians: dict[str, dict[str, float]], tuning: dict[str, float]) -> dict:
    controllers = {c: {"source": {"source": "results", "group": "arm", "best_fitness": f,
                                  "run": i}}
                   for i, (c, f) in enumerate(tuning.items())}
    controllers["baseline"] = {"source": {"source": "baseline"}}
    stats = {c: {cond: {"fitness": {"median": v}} for cond, v in m.items()}
             for c, m in medians.items()}
    return {"controllers": controllers, "stats": stats, "ranking": {}}


def test_best_tuning_run_ranked_per_condition_with_ties_sharing_the_better_rank() -> None:
    medians = {"r0": {"linear": 3.0, "nominal": 5.0, "current": 9.0},
               "r1": {"linear": 1.0, "nominal": 5.0, "current": 2.0},  # best tuning fitness
               "r2": {"linear": 2.0, "nominal": 4.0, "current": 1.0},
               "baseline": {"linear": 0.5, "nominal": 0.5, "current": 0.5}}
    study = _study(medians, {"r0": 10.0, "r1": 7.0, "r2": 8.0})
    out = best_run_ranks(study)
    assert out == {"arm": {"run": "r1", "tuning_fitness": 7.0, "runs": 3,
                           "ranks": {"linear": 1, "nominal": 2, "current": 2},
                           "families": ["current"]}}


def test_the_statement_counts_the_conditions_where_it_is_lowest() -> None:
    medians = {"r0": {"linear": 3.0, "nominal": 5.0}, "r1": {"linear": 1.0, "nominal": 6.0}}
    summary = {"name": "rb", "studies": {"heading": _study(medians, {"r0": 2.0, "r1": 1.0})}}
    statements, _, groups = robustness_findings(Path("summary.json"), summary)
    (st,) = [s for s in statements if s["id"] == "robustness.rb/heading.arm.best_run_rank"]
    assert st["numbers"]["ranks"] == {"linear": 1, "nominal": 2}
    assert st["numbers"]["lowest_in"] == 1 and st["numbers"]["conditions"] == 2
    assert "linear 1, nominal 2" in st["text"] and "in 1 of 2 conditions" in st["text"]


def test_groups_without_tuning_fitness_or_of_one_run_are_left_out() -> None:
    medians = {"r0": {"linear": 3.0}, "r1": {"linear": 1.0}}
    study = _study(medians, {"r0": 2.0, "r1": 1.0})
    study["controllers"]["r0"]["source"].pop("best_fitness")
    assert best_run_ranks(study) == {}
    alone = _study({"r0": {"linear": 3.0}}, {"r0": 2.0})
    assert best_run_ranks(alone) == {}


def test_page_cells_count_the_cells_and_ranks_of_the_statements(tmp_path: Path) -> None:
    """best_run_cells over two groups' statements: counts and ranks recomputed by hand."""
    import json

    from auv_mj.report.pages.robustness_cells import best_run_cells
    from auv_mj.report.pages.snapshot import Snapshot

    def st(group: str, ranks: dict[str, int]) -> dict:
        return {"id": f"robustness.rb/depth.{group}.best_run_rank",
                "numbers": {"runs": 20, "ranks": ranks, "families": ["current", "fin_servo"]}}

    part = tmp_path / "robustness_every_run"
    part.mkdir()
    statements = [st("linear_ibka", {"linear": 1, "nominal": 1, "current": 1, "fin_servo": 7}),
                  st("linear_pso", {"linear": 2, "nominal": 3, "current": 4, "fin_servo": 20}),
                  {"id": "robustness.rb/heading.linear_ibka.best_run_rank",
                   "numbers": {"runs": 20, "ranks": {"current": 9}, "families": ["current"]}}]
    (part / "findings.json").write_text(json.dumps({"statements": statements}))
    cells = best_run_cells(Snapshot(tmp_path).robustness_every_run, "rb/depth")
    assert cells["groups"] == ["linear_ibka", "linear_pso"]
    assert cells["nominal_lowest"] == 1
    assert cells["cells"] == 4 and cells["cells_lowest"] == 1
    assert cells["median_rank"] == 5.5 and cells["worst_rank"] == 20  # ranks 1, 4, 7, 20
    assert best_run_cells(Snapshot(tmp_path).robustness_every_run, "rb/other") == {}
