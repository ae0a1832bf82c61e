"""The generated findings blocks of docs/results/*.md (``auv-mj findings pages``): the committed
pages equal a fresh render of the committed snapshot docs/findings/ (byte for byte inside the
markers), the templates state no number of their own, the phrase helpers say what they should
(expected strings written by hand), and the rendered text follows the snapshot's data."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from auv_mj.errors import InputError
from auv_mj.report.pages import phrases
from auv_mj.report.pages.render import (
    BEGIN,
    END,
    PAGES,
    README_PAGE,
    TEMPLATES,
    render_block,
    splice,
)
from auv_mj.report.pages.snapshot import Snapshot, cell_number, markdown_tables

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SNAPSHOT = DOCS / "findings"
RESULTS = DOCS / "results"
BLOCK = re.compile(re.escape(BEGIN) + r"(.*?)" + re.escape(END), re.S)
# a number as the mutation check of the findings reads it: not part of a name (W1, run003), a
# path or a longer number
NUMERAL = re.compile(r"(?<![\w./`#-])[+\-\u2212]?\d+(?:\.\d+)?(?![\w./`])")
# names that hold a numeral but state no finding: the paper's two claims
NAMES = re.compile(r"\bClaim [12]\b")


def committed_block(name: str) -> str:
    blocks = BLOCK.findall((RESULTS / PAGES[name].markdown).read_text(encoding="utf-8"))
    assert len(blocks) == 1, f"{PAGES[name].markdown}: expected one findings block"
    return blocks[0]


@pytest.fixture(scope="module")
def fresh() -> dict[str, str]:
    return {name: render_block(page, SNAPSHOT) for name, page in PAGES.items()}


@pytest.mark.parametrize("name", PAGES)
def test_committed_page_is_the_render_of_the_snapshot(name: str, fresh: dict[str, str]) -> None:
    assert committed_block(name) == fresh[name], (
        f"docs/results/{PAGES[name].markdown} differs from a fresh render of docs/findings: run "
        "`auv-mj findings pages --snapshot docs/findings --out docs/results`")


def test_the_readme_block_is_the_render_of_the_snapshot() -> None:
    """README.md's "Findings at a glance" is generated too: any changed number, sign or count
    in it differs from the render."""
    blocks = BLOCK.findall((ROOT / "README.md").read_text(encoding="utf-8"))
    assert len(blocks) == 1, "README.md: expected one findings block"
    assert blocks[0] == render_block(README_PAGE, SNAPSHOT), (
        "README.md's findings block differs from a fresh render of docs/findings: run "
        "`auv-mj findings pages --snapshot docs/findings --readme README.md`")
    # one bullet per study part the snapshot holds, each with its link
    for page in ("protocol", "controllers_fair", "missions", "navigation"):
        assert f"(docs/results/{page}.md)" in blocks[0]


@pytest.mark.parametrize("template", [p.template for p in PAGES.values()] + [README_PAGE.template])
def test_templates_state_no_number_of_their_own(template: str) -> None:
    text = (TEMPLATES / template).read_text(encoding="utf-8")
    prose = NAMES.sub(" ", re.sub(r"\{\{.*?\}\}|\{%.*?%\}|\{#.*?#\}", " ", text, flags=re.S))
    bare = NUMERAL.findall(prose)
    assert not bare, f"{template}: numerals outside placeholders: {bare}"


def test_no_findings_block_outside_the_generated_pages() -> None:
    generated = {RESULTS / p.markdown for p in PAGES.values()} | {ROOT / README_PAGE.markdown}
    others = [p for p in [ROOT / "README.md", *DOCS.rglob("*.md")]
              if p not in generated and BEGIN in p.read_text(encoding="utf-8")]
    assert not others, f"findings blocks that are not generated: {others}"


# ---- the helpers, on hand-made values ---------------------------------------------------------
def test_number_formats() -> None:
    assert phrases.percent(116.44) == "+116 %" and phrases.percent(-45.6) == "-46 %"
    assert phrases.percent(-0.04, 1) == "+0.0 %" and phrases.signed(7.25, 1) == "+7.2"
    assert phrases.sig(1308.48) == "1308" and phrases.sig(622.292) == "622.3"
    assert phrases.sig(0.0121123) == "0.01211" and phrases.sig(1.8288, 6) == "1.8288"
    assert phrases.sig(5.0, 6) == "5" and phrases.sig(45676.0) == "45676"
    assert phrases.magnitude(-63.5, 0) == "64" and phrases.fixed(0.0625, 3) == "0.062"
    assert phrases.loses(1.23) == "loses 1.2 %" and phrases.loses(-0.3) == "gains 0.3 %"


def test_ordinal_and_counts() -> None:
    assert [phrases.ordinal(n) for n in (1, 2, 3, 4, 11, 12, 13, 21, 22, 103)] == [
        "1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "22nd", "103rd"]
    assert phrases.count_of(12, 14) == "12 of 14"
    assert phrases.share(4, 6, "depth studies") == "in 4 of the 6 depth studies"
    assert phrases.share(8, 8, "heading studies") == "in all 8 heading studies"
    assert phrases.share(0, 6, "depth studies") == "in none of the 6 depth studies"
    assert phrases.share(2, 2, "arms") == "in both arms"


def test_ranges() -> None:
    assert phrases.num_range(0.0072, 0.0002, "sig", 2) == "0.0002-0.0072"
    assert phrases.num_range(32.4, 65.6, "fixed", 0) == "32-66"
    assert phrases.num_range(622.31, 622.29) == "622.3"


def test_orderings_and_ranks() -> None:
    order = "woa_dim < gwo < ibka = bka < woa < ga < pso"
    assert phrases.order_groups("a < b = c") == [["a"], ["b", "c"]]
    assert phrases.order_upto(order, "ibka") == "woa_dim < gwo < ibka = bka"
    assert phrases.order_upto(order, "gwo", extra=1) == "woa_dim < gwo < ibka = bka"
    assert phrases.rank_of(order, "ibka") == "3rd of 7"
    assert phrases.rank_of(order, "bka") == "3rd of 7"
    assert phrases.rank_of(order, "woa") == "5th of 7"
    assert phrases.rank_of(order, "pso") == "last of 7"
    assert phrases.rank_of("ibka = bka", "ibka") == "1st of 2"
    assert phrases.tied_with(order, "ibka") == ["bka"]
    assert phrases.places(["a < ibka < b", "ibka < a < b", "a < b < ibka"], "ibka") == \
        "1st, 2nd and last of 3"
    assert phrases.best_groups("ibka = bka < pso", ["woa_dim"]) == "IBKA = BKA"
    assert phrases.best_groups("woa_dim < pso < ga", ["woa_dim"]) == "PSO"
    counts = phrases.best_counts(["woa_dim < pso", "pso < gwo", "woa_dim < gwo"])
    assert counts == [("woa_dim", 2), ("PSO", 1)]
    assert phrases.counts_phrase(counts, 3, "studies") == "woa_dim in 2 of the 3 studies and PSO in 1"


def test_significance_lists() -> None:
    p = "bka=1 ga=0.0073 gwo=1 pso=0.033 woa=0.0073"
    assert phrases.significance("ga pso woa", "", p) == (
        "significantly better than GA (p_Holm = 0.0073), WOA (0.0073) and PSO (0.033)")
    assert phrases.significance("", "gwo pso woa_dim", "gwo=0.0013 pso=0.0013 woa_dim=0.0013") \
        == "significantly worse than GWO, PSO and woa_dim (p_Holm = 0.0013 each)"
    assert phrases.significance("ga", "gwo", "ga=0.014 gwo=0.026") == (
        "significantly better than GA (p_Holm = 0.014); significantly worse than GWO "
        "(p_Holm = 0.026)")
    assert phrases.significance("", "", "bka=1 ga=0.38 woa=0.14") == \
        "no significant difference (p_Holm >= 0.14)"
    assert phrases.significance("", "", "bka=1") == "no significant difference (p_Holm = 1)"
    assert phrases.name_list(["de"]) == "DE" and phrases.name_list([]) == "none"
    assert phrases.verdict(True) == "holds" and phrases.verdict(False) == "fails"


def test_a12_magnitude() -> None:
    assert [phrases.a12_magnitude(a) for a in (0.5, 0.47, 0.56, 0.36, 0.3, 0.2, 0.9)] == [
        "negligible", "negligible", "small", "medium", "medium", "large", "large"]


def test_robustness_helpers() -> None:
    assert phrases.pct_change(286.9, 283.4) == pytest.approx(100 * (286.9 / 283.4 - 1))
    assert phrases.ranges_overlap({"min": 1, "max": 3}, {"min": 2, "max": 5})
    assert not phrases.ranges_overlap({"min": 1, "max": 2}, {"min": 2.5, "max": 5})
    assert phrases.smallest_signed_rank_p(5) == 0.0625
    assert phrases.find("x 45676 closed-loop runs", r"(\d+) closed") == "45676"
    assert phrases.find(None, "x") is None


def test_markdown_tables_and_cells() -> None:
    text = "# t\n\n| a | b |\n|---|---|\n| x | +58.0 % |\n| y | - |\n\n## s\n| c |\n|---|\n| 1 |\n"
    tables = markdown_tables(text)
    assert tables["t"] == [{"a": "x", "b": "+58.0 %"}, {"a": "y", "b": "-"}]
    assert tables["s"] == [{"c": "1"}]
    assert cell_number("+58.0 %") == 58.0 and cell_number("2.642e+04") == 26420.0
    assert cell_number("-") is None


def test_splice_replaces_only_the_block() -> None:
    page = f"head\n{BEGIN}\nold\n{END}\ntail\n"
    assert splice(page, "\nnew\n") == f"head\n{BEGIN}\nnew\n{END}\ntail\n"
    with pytest.raises(InputError, match="no <!-- findings:begin"):
        splice("no block", "x")


# ---- the render follows the data ----------------------------------------------------------------
@pytest.fixture
def snapshot_copy(tmp_path: Path) -> Path:
    """The snapshot's text files (no figures) in a temporary folder."""
    dst = tmp_path / "findings"
    shutil.copytree(SNAPSHOT, dst, ignore=shutil.ignore_patterns("*.png"))
    return dst


def test_changing_one_table_number_changes_the_page(snapshot_copy: Path) -> None:
    before = render_block(PAGES["protocol"], snapshot_copy)
    csv_path = snapshot_copy / "protocol" / "findings.csv"
    text = csv_path.read_text()
    row = Snapshot(snapshot_copy).protocol.row("depth_six/paper_linear")
    old = repr(row["ibka_best_run_IAE_pct"])
    assert old in text
    csv_path.write_text(text.replace(old, repr(row["ibka_best_run_IAE_pct"] * 0.5), 1))
    after = render_block(PAGES["protocol"], snapshot_copy)
    assert "| -64 % / -64 % (-60 %) |" in before and "| -32 % / -64 % (-60 %) |" in after


def test_a_changed_order_changes_the_rank(snapshot_copy: Path) -> None:
    csv_path = snapshot_copy / "protocol" / "findings.csv"
    text = csv_path.read_text()
    old = "bka_paper = ibka_paper < woa_dim < gwo < ibka = bka < woa < ga < pso"
    assert text.count(old) == 1
    before = render_block(PAGES["protocol"], snapshot_copy)
    assert "| 5th of 9 with BKA (bka_paper = ibka_paper < woa_dim < gwo < ibka = bka);" in before
    csv_path.write_text(text.replace(
        old, "ibka = bka < bka_paper = ibka_paper < woa_dim < gwo < woa < ga < pso"))
    after = render_block(PAGES["protocol"], snapshot_copy)
    assert "| 1st of 9 with BKA (ibka = bka);" in after


def test_robustness_numbers_follow_robustness_csv(snapshot_copy: Path) -> None:
    path = snapshot_copy / "robustness" / "robustness.csv"
    lines = path.read_text().splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("robustness/heading,linear_ibka,"))
    cells = lines[i].split(",")
    cols = lines[0].split(",")
    cells[cols.index("nominal")] = str(float(cells[cols.index("linear")]) * 1.1)
    lines[i] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    after = render_block(PAGES["robustness"], snapshot_copy)
    assert "(283.4 -> 311.7)" in after


def test_a_missing_optional_part_is_left_out(snapshot_copy: Path) -> None:
    shutil.rmtree(snapshot_copy / "equal_evaluations")
    text = render_block(PAGES["protocol"], snapshot_copy)
    assert "At equal evaluations, each algorithm" not in text and "Claim 2" in text


def test_the_paper_preset_bullet_needs_its_statements(snapshot_copy: Path) -> None:
    """The preset's labels (ibka_paper, bka_paper) count in the ranks from findings.csv; the
    preset's own bullet needs its statements (claim1_ibka_paper, ...) in findings.json: without
    them no bullet rather than numbers from nowhere, and the ranks stay."""
    rank = "| 5th of 9 with BKA (bka_paper = ibka_paper < woa_dim < gwo < ibka = bka);"
    before = render_block(PAGES["protocol"], snapshot_copy)
    assert rank in before and "The paper's equations as printed" in before
    json_path = snapshot_copy / "protocol" / "findings.json"
    data = json.loads(json_path.read_text())
    kept = [st for st in data["statements"] if "ibka_paper" not in st["id"]]
    assert len(kept) < len(data["statements"])
    json_path.write_text(json.dumps({**data, "statements": kept}))
    after = render_block(PAGES["protocol"], snapshot_copy)
    assert rank in after and "The paper's equations as printed" not in after


def test_fastest_agrees_with_the_tuners_report() -> None:
    """The page's "fastest" (tuner_cells.fastest on the CSV) names the tuner and median that the
    tuners report's own findings.md names ("fewest evaluations gp, median 90"), in every study,
    budget and target, and "no tuner" where the report says none reaches it."""
    from auv_mj.report.pages.tuner_cells import evals_median, fastest

    part = Snapshot(SNAPSHOT).tuners
    rows = part.csv("evaluations_to_target.csv")
    study = None
    checked = 0
    for line in (part.text("findings.md") or "").splitlines():
        if m := re.match(r"## (\S+) \(f\* = ", line):
            study = m.group(1)
        elif m := re.match(r"- Budget (\d+), (\d+)% target: (.*)", line):
            budget, target, said = int(m.group(1)), int(m.group(2)), m.group(3)
            got = fastest(rows, study, budget, target)
            if said.startswith("fewest evaluations"):
                name, median = re.match(r"fewest evaluations (\w+), median ([0-9.]+)", said).groups()
                assert got is not None and got["tuner"] == name, (study, budget, target)
                assert evals_median(got, target) == float(median)
            else:
                assert got is None, (study, budget, target, said)
            checked += 1
    assert checked == 36


def test_leader_blocks_agree_with_the_recomputed_tests() -> None:
    """The page's tests among the leading tuners (tuner_cells.leader_blocks on the report's
    paired_vs_best.csv) name, block by block, the leader and the tuners it beats that
    ``auv-mj findings`` states from the per-run data (``tuners/tests/findings.json``,
    ``tuners.<study>.<budget>``): two code paths from two files."""
    from auv_mj.report.pages.tuner_cells import leader_blocks

    snap = Snapshot(SNAPSHOT)
    blocks = leader_blocks(snap.tuners.csv("paired_vs_best.csv"))
    tests = snap.part("tuners/tests")
    for b in blocks:
        st = tests.statement(f"tuners.{b['study']}.{b['budget']:g}")
        assert st is not None, b
        assert st["lowest_median"] == b["leader"]
        assert sorted(st["lowest_median_better_than"]) == b["better_than"]
        assert sorted(st["lowest_median_indistinguishable_from"]) == b["indistinguishable"]
    multiplicity = tests.statement("tuners.multiplicity")
    assert multiplicity["blocks"] == len(blocks) == 18
    assert multiplicity["tests_vs_lowest_median"] == sum(b["tests"] for b in blocks)


def test_missing_study_parts_are_said_or_refused(snapshot_copy: Path) -> None:
    shutil.rmtree(snapshot_copy / "tuners")
    shutil.rmtree(snapshot_copy / "controllers")
    assert "has no tuners tables" in render_block(PAGES["tuners"], snapshot_copy)
    assert "has no controllers findings" in render_block(PAGES["controllers"], snapshot_copy)
    shutil.rmtree(snapshot_copy / "protocol")
    with pytest.raises(InputError, match="protocol.md.j2: "):
        render_block(PAGES["protocol"], snapshot_copy)


# ---- the missions page ------------------------------------------------------------------------
def _cell(mission: str, family: str, tuner: str, median: float | None, baseline: float,
          q75: float | None = None, role: str = "validation") -> dict:
    return {"mission": mission, "role": role, "family": family, "tuner": tuner,
            "median_fitness": median, "fitness_q75": q75, "baseline_fitness": baseline}


def test_mission_cells_verdicts_on_hand_made_cells() -> None:
    from auv_mj.report.pages import mission_cells as mc

    cells = [_cell("m1", "f", "a", 2.0, 3.0), _cell("m1", "f", "b", 1.0, 3.0),
             _cell("m1", "g", "a", 1.5, 2.0), _cell("m1", "g", "b", None, 2.0),
             _cell("m2", "f", "a", None, 3.0), _cell("m2", "f", "b", None, 3.0, q75=None),
             _cell("m2", "g", "a", 4.0, 5.0, q75=60.0), _cell("m2", "g", "b", 6.0, 5.0)]
    assert mc.best_tuner(cells, "m1", "f")["tuner"] == "b"
    assert mc.best_tuner(cells, "m1", "g")["tuner"] == "a"  # inf (None) never wins
    assert mc.best_tuner(cells, "m2", "f") is None
    assert mc.best_family(cells, "m1") == "f" and mc.best_family(cells, "m2") == "g"
    assert mc.lowest_counts(cells) == ([("a", 2), ("b", 1)], 3)
    assert mc.mean_median(cells, ["m1", "m2"], "g", "a") == 2.75
    assert mc.mean_median(cells, ["m1", "m2"], "f", "a") == float("inf")
    assert mc.tuned_below_baseline(cells, "f", "m1")
    assert not mc.tuned_below_baseline(cells, "g", "m1")  # b does not complete m1
    assert not mc.tuned_below_baseline(cells, "g", "m2")  # b is above the baseline
    assert [r["tuner"] for r in mc.chattering(cells, "g", ["m2"])] == ["a"]  # 60 > 10 x 5
    assert mc.chattering(cells, "f", ["m1", "m2"]) == []
    assert mc.labels(cells, "tuner") == ["a", "b"]
    assert mc.labels(cells, "mission", family="g", median_fitness=4.0) == ["m2"]
    assert mc.family_name("mss_autopilots") == "MSS autopilots" and mc.family_name("x") == "x"


def test_mission_tests_and_runs_helpers_on_hand_made_rows() -> None:
    from auv_mj.report.pages import mission_cells as mc

    t1 = {"mission": "m", "group": "family", "within": "f", "a": "ibka", "b": "gp",
          "median_difference_b_minus_a": -0.3, "significant": True}
    t2 = {"mission": "m", "group": "family", "within": "f", "a": "gp", "b": "cmaes",
          "median_difference_b_minus_a": 0.4, "significant": False}
    t3 = {"mission": "m", "group": "tuner", "within": "gp", "a": "f", "b": "g",
          "median_difference_b_minus_a": 0.1, "significant": True}
    tests = [t1, t2, t3]
    assert mc.better_worse(t1) == ("gp", "ibka") and mc.better_worse(t2) == ("gp", "cmaes")
    assert mc.pair_tests(tests, "m", "family") == [t1, t2]
    assert mc.pair_tests(tests, "m", "family", "f", "cmaes") == [t2]
    assert mc.pair_tests(tests, "m", "tuner", involving="g") == [t3]
    assert mc.pair_tests(tests, "other", "family") == []
    runs = [{"family": "f", "tuner": "a", "run": 0, "seed": 7, "parameters": "x.k=1 guidance.d=5"},
            {"family": "f", "tuner": "b", "run": 0, "seed": 7, "parameters": "x.k=3 guidance.d=6"},
            {"family": "f", "tuner": "b", "run": 1, "seed": 8, "parameters": "x.k=2"},
            {"family": "f", "tuner": "baseline", "run": None, "seed": None, "parameters": "x.k=9"}]
    assert mc.parameter_values(runs[:3], "x.k") == [1.0, 3.0, 2.0]
    assert mc.parameter_values(runs, "guidance.d") == [5.0, 6.0]
    assert mc.parameter_names(runs) == ["x.k", "guidance.d"]
    assert [r["tuner"] for r in mc.run_rows(runs, "f", tuned=False)] == ["baseline"]
    assert len(mc.run_rows(runs, "f")) == 3
    assert mc.same_seeds(runs)
    assert not mc.same_seeds([*runs, {"family": "g", "tuner": "a", "run": 1, "seed": 9}])
    assert mc.median([3, 1, 2]) == 2 and mc.median([4, 1, 2, 3]) == 2.5


def test_mission_verdicts_agree_with_the_study_statements() -> None:
    """The page's verdicts (mission_cells on the CSV tables) name what the study's own findings
    code wrote in findings.json: the best family and tuner per mission, the counts of
    significant tests, each family's mean over the validation missions and the ranking."""
    from auv_mj.report.pages import mission_cells as mc

    part = Snapshot(SNAPSHOT).missions
    cells, tests = part.csv("missions_cells.csv"), part.csv("missions_tests.csv")
    missions = mc.labels(cells, "mission")
    valid = mc.labels(cells, "mission", role="validation")
    for m in missions:
        st = part.statement(f"missions.best.{m}")
        fam = mc.best_family(cells, m)
        assert (fam, mc.best_tuner(cells, m, fam)["tuner"]) == (st["family"], st["tuner"]), m
        for group in ("family", "tuner"):
            st = part.statement(f"missions.tests.{group}.{m}")
            pairs_ = mc.pair_tests(tests, m, group)
            assert (len(pairs_), sum(bool(t["significant"]) for t in pairs_)) == (
                st["comparisons"], st["significant"]), (m, group)
            assert all(bool(t["significant"]) == (t["p_holm"] < st["alpha"]) for t in pairs_)
    means = {}
    for fam in mc.labels(cells, "family"):
        st = part.statement(f"missions.validation.{fam}")
        for tuner, value in st["mean_median_fitness"].items():
            got = mc.mean_median(cells, valid, fam, tuner)
            assert got == pytest.approx(value) if value is not None else got == float("inf")
        means[fam] = min(mc.mean_median(cells, valid, fam, t) for t in mc.labels(cells, "tuner"))
    assert sorted(means, key=means.get) == part.statement("missions.validation.best_family")["ranking"]


@pytest.fixture
def missions_copy(tmp_path: Path) -> Path:
    dst = tmp_path / "findings"
    shutil.copytree(SNAPSHOT / "missions", dst / "missions")
    return dst


def _edit_cell(snapshot: Path, mission: str, family: str, tuner: str, **values: float) -> None:
    path = snapshot / "missions" / "missions_cells.csv"
    lines = path.read_text().splitlines()
    cols = lines[0].split(",")
    for i, line in enumerate(lines):
        cells = line.split(",")
        if cells[:4] == [mission, "validation", family, tuner]:
            for k, v in values.items():
                cells[cols.index(k)] = repr(v)
            lines[i] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")


def test_the_missions_page_follows_its_cells(missions_copy: Path) -> None:
    before = render_block(PAGES["missions"], missions_copy)
    row = "| validation: `remus100_alos3d` | **0.5369** (GP; baseline 0.9587) | 0.6857 (CMA-ES; "
    assert row in before
    # the LQR tuned by IBKA becomes the best on the whole mission: the bold moves
    _edit_cell(missions_copy, "remus100_alos3d", "lqr", "ibka", median_fitness=0.25)
    after = render_block(PAGES["missions"], missions_copy)
    assert "| validation: `remus100_alos3d` | 0.5369 (GP; baseline 0.9587) | 0.6857 (CMA-ES; " \
           "baseline 1.043) | **0.25** (IBKA; baseline 1.047) |" in after
    assert "On the tuning mission and on `remus100_crosscurrent_descent`, the MSS autopilots" in after
    assert "GP has the lowest median in 8 of 11 (mission,\n  family) cells with a finite one, " \
           "CMA-ES in 2, IBKA in 1" in after


def test_the_missions_page_says_when_a_family_stops_beating_its_baseline(
        missions_copy: Path) -> None:
    _edit_cell(missions_copy, "remus100_lawnmower", "mpc", "ibka", median_fitness=3.5)
    after = render_block(PAGES["missions"], missions_copy)
    assert "the MPC on `remus100_alos3d` and `remus100_crosscurrent_descent`; the LQR on every " \
           "validation mission." in after
    assert "The LQR take the same short" in after
    shutil.rmtree(missions_copy / "missions")
    assert "has no missions findings" in render_block(PAGES["missions"], missions_copy)


# ---- the navigation page ----------------------------------------------------------------------
def test_navigation_cells_on_hand_made_rows() -> None:
    from auv_mj.report.pages import navigation_cells as nc

    arms = [{"scenario": "s", "family": "f", "arm": "truth", "median_degradation_pct": 7.0},
            {"scenario": "s", "family": "g", "arm": "truth", "median_degradation_pct": 3.0},
            {"scenario": "s", "family": "f", "arm": "ins", "median_degradation_pct": 1.0}]
    assert [r["family"] for r in nc.least_degrading(arms, "s", "truth")] == ["g", "f"]
    assert nc.arm_row(arms, "s", "f", "ins") is arms[2]
    with pytest.raises(KeyError):
        nc.arm_row(arms, "s", "g", "ins")
    pairs = [{"scenario": "s", "family": "f", "quantity": "fitness_on_ins", "p_holm": 0.01}]
    assert nc.pair_row(pairs, "s", "f", "fitness_on_ins") is pairs[0]
    summary = [{"study": "h", "condition": c, "controller": k, "fitness_median": v}
               for c, k, v in [("nominal", "a", 100.0), ("nominal", "b", 200.0),
                               ("nominal", "c", 50.0), ("ins", "a", 110.0), ("ins", "b", 220.0),
                               ("ins", "c", 50.0), ("fault", "a", 150.0), ("fault", "b", 200.0),
                               ("fault", "c", 100.0)]]
    assert nc.condition_changes(summary, "h", "ins") == pytest.approx({"a": 10, "b": 10, "c": 0})
    assert nc.worst_condition(summary, "h") == ("fault", pytest.approx(50.0))  # median 0, 50, 100
    assert len(nc.perturbed(summary)) == 6


def test_navigation_verdicts_agree_with_the_study_statements() -> None:
    """The least-degrading family per scenario and arm (navigation_cells on findings.json's arms)
    is the one the study's own findings name, and the robustness run's median changes are those
    its findings.md states (per-controller changes at its 0.1 % rounding)."""
    from auv_mj.report.pages import navigation_cells as nc
    from auv_mj.report.pages.mission_cells import median

    part = Snapshot(SNAPSHOT).navigation
    arms = part.json["arms"]
    for s in {r["scenario"] for r in arms}:
        for arm in ("truth", "ins"):
            st = part.statement(f"navigation_least_degradation_{s}_{arm}")
            assert nc.least_degrading(arms, s, arm)[0]["family"] == st["family"], (s, arm)
    summary = part.csv("robustness/tables/summary.csv")
    text = part.text("robustness/findings.md")
    for study in ("heading", "depth"):
        section = text.split(f"## {study}:", 1)[1].split("\n## ", 1)[0]
        for cond in {r["condition"] for r in nc.perturbed(summary) if r["study"] == study}:
            m = re.search(rf"Family {cond} \(.*?\): the median fitness changes by ([+\-][0-9.]+) %"
                          rf".*?per controller: (.*?); median change", section)
            if m is None:  # the mildest family is stated on its own line
                m2 = re.search(rf"Mildest family: {cond} \(([+\-][0-9.]+) %", section)
                assert m2, (study, cond)
                stated = float(m2.group(1))
            else:
                stated = float(m.group(1))
                for item in m.group(2).split(", "):
                    name, pct = item.split(" ", 1)
                    got = nc.condition_changes(summary, study, cond)[name]
                    assert abs(got - float(pct.rstrip(" %"))) <= 0.05 + 1e-9, (study, cond, name)
            assert abs(median(nc.condition_changes(summary, study, cond).values()) - stated) \
                <= 0.05 + 1e-9, (study, cond)


def test_the_navigation_page_follows_its_arms(tmp_path: Path) -> None:
    import json

    dst = tmp_path / "findings"
    shutil.copytree(SNAPSHOT / "navigation", dst / "navigation")
    path = dst / "navigation" / "findings.json"
    data = json.loads(path.read_text())
    for r in data["arms"]:  # the LQR degrades least on the depth sine when tuned on the truth
        if (r["scenario"], r["family"], r["arm"]) == ("depth_feasible", "lqr", "truth"):
            r["median_degradation_pct"] = 20.0
    for r in data["pairs"]:  # and tuning with the INS no longer buys the MPC anything there
        if (r["scenario"], r["family"], r["quantity"]) == ("depth_feasible", "mpc", "fitness_on_ins"):
            r["p_holm"] = 0.5
    path.write_text(json.dumps(data))
    after = render_block(PAGES["navigation"], dst)
    (mpc,) = [r["median_degradation_pct"] for r in data["arms"]
              if (r["scenario"], r["family"], r["arm"]) == ("depth_feasible", "mpc", "truth")]
    assert f"the LQR on the depth sine (20 % against {phrases.sig(mpc, 3)} %)" in after
    assert "on the depth sine the gain on the INS is significant for the LQR only:" in after
    shutil.rmtree(dst / "navigation")
    assert "has no navigation findings" in render_block(PAGES["navigation"], dst)


# ---- the like-for-like controllers page (auv_mj.report.pages.controllers_fair_cells) ------------
def _fair_run(scenario: str, family: str, run: int, fitness: float | None,
              plant: str = "linear") -> dict:
    return {"scenario": scenario, "plant": plant, "family": family, "run": float(run),
            "seed": float(100 + run), "best_fitness": fitness, "nfev": 200.0}


def _holm_by_hand(p: list[float]) -> list[float]:
    """Holm's step-down adjustment written out (independent of auv_mj.report.stats.holm)."""
    order = sorted(range(len(p)), key=lambda i: p[i])
    out, running = [0.0] * len(p), 0.0
    for k, i in enumerate(order):
        running = max(running, min(1.0, (len(p) - k) * p[i]))
        out[i] = running
    return out


def test_fair_cells_helpers_on_hand_made_rows() -> None:
    from itertools import combinations_with_replacement

    from scipy import stats as sps

    from auv_mj.report.pages import controllers_fair_cells as fc

    without = [10.0, 12.0, 9.0, 11.0, 13.0, 8.0]
    with_ = [7.0, 12.5, 6.0, 5.0, 9.5, 7.9]  # differences -3, +0.5, -3, -6, -3.5, -0.1
    runs = ([_fair_run("w1", "lqr", i, v) for i, v in enumerate(without)]
            + [_fair_run("w1", "lqr_preview", i, v) for i, v in enumerate(with_)]
            + [_fair_run("w1", "mpc", i, None if i == 0 else 6.0) for i in range(6)])
    assert fc.cells(runs) == [("w1", "linear")]
    assert fc.families(runs) == ["lqr", "lqr_preview", "mpc"]
    assert fc.same_seeds(runs)
    assert fc.median_fitness(runs, "w1", "linear", "lqr") == 10.5  # (10 + 11) / 2
    assert fc.median_fitness(runs, "w1", "linear", "mpc") == 6.0  # the empty run counts as inf
    assert fc.best_family(runs, "w1", "linear") == "mpc"
    [g] = fc.preview_gains(runs, [("lqr", "lqr_preview")])
    d = [b - a for a, b in zip(without, with_, strict=True)]
    assert g["n_pairs"] == 6
    assert g["change_pct"] == pytest.approx(100 * (7.45 / 10.5 - 1))  # medians 7.45 and 10.5
    assert g["p_value"] == pytest.approx(sps.wilcoxon(d, method="exact").pvalue)
    assert g["p_holm"] == g["p_value"]  # one comparison
    walsh = sorted((a + b) / 2 for a, b in combinations_with_replacement(d, 2))
    assert len(walsh) == 21 and g["hl"] == pytest.approx(walsh[10])  # the median Walsh average
    wins = sum((y < x) + 0.5 * (y == x) for y in with_ for x in without)
    assert g["a12"] == pytest.approx(wins / 36)
    assert g["significant"] == (g["p_holm"] < fc.ALPHA)
    rob = [{"study": "s/heading", "controller": f"{f}_cmaes_run00{i}", "source": "x", "linear": 1.0,
            "nominal": 10.0, "current": cur, "fin_servo": 10.0, "linear_to_nominal_pct": 0.0,
            "first_in_families": 0.0}
           for f, curs in (("lqr", (11.0, 12.0, 15.0)), ("lqr_preview", (9.0, 10.0, 10.0)))
           for i, cur in enumerate(curs)]
    assert fc.perturbations(rob) == ["current", "fin_servo"]
    assert fc.controller_family("lqr_preview_cmaes_run003") == "lqr_preview"
    assert fc.degradation(rob, "s/heading", "lqr", "current") == pytest.approx(
        {"n": 3, "median": 20.0, "min": 10.0, "max": 50.0})
    assert fc.degradation(rob, "s/heading", "lqr_preview", "current")["median"] == 0.0
    assert fc.degradation(rob, "s/depth", "lqr", "current")["n"] == 0


def test_fair_runs_agree_with_the_controllers_tables() -> None:
    """runs.csv (the per-run rows) reproduces the medians of ``auv-mj controllers``' nominal table
    and every p-value of its family tests (scipy's exact Wilcoxon, Holm by hand)."""
    from scipy import stats as sps

    from auv_mj.report.pages import controllers_fair_cells as fc

    part = Snapshot(SNAPSHOT).controllers_fair
    runs = part.csv("runs.csv")
    assert len(runs) == 240 and fc.same_seeds(runs)
    for r in part.csv("tables/controllers_nominal.csv"):
        assert fc.median_fitness(runs, r["scenario"], r["plant"], r["family"]) == pytest.approx(
            r["median_fitness"], rel=5e-4), r
    tests = part.csv("tables/controllers_family_tests.csv")
    for scenario, plant in fc.cells(runs):
        cell = [t for t in tests if (t["scenario"], t["plant"]) == (scenario, plant)]
        p = []
        for t in cell:
            best = fc.run_fitness(runs, scenario, plant, t["best_family"])
            other = fc.run_fitness(runs, scenario, plant, t["family"])
            d = [other[i] - best[i] for i in sorted(best)]
            p.append(sps.wilcoxon(d, method="exact").pvalue)
            assert t["p_value"] == pytest.approx(p[-1], rel=5e-4), t
        for t, ph in zip(cell, _holm_by_hand(p), strict=True):
            assert t["p_holm"] == pytest.approx(ph, rel=5e-4), t


def _edit_csv(path: Path, edit) -> None:
    import csv

    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        edit(r)
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


def test_the_fair_page_follows_its_runs_and_robustness(tmp_path: Path) -> None:
    dst = tmp_path / "findings"
    shutil.copytree(SNAPSHOT / "controllers_fair", dst / "controllers_fair")
    before = render_block(PAGES["controllers_fair"], dst)
    assert "- **`heading` / mujoco: MPC has the lowest median**" in before

    def faster_pid_preview(r: dict) -> None:  # PID with preview halves on the MuJoCo heading step
        if (r["scenario"], r["plant"], r["family"]) == ("heading", "mujoco", "pid_preview"):
            r["best_fitness"] = str(float(r["best_fitness"]) / 2)

    _edit_csv(dst / "controllers_fair" / "runs.csv", faster_pid_preview)
    after = render_block(PAGES["controllers_fair"], dst)
    assert "- **`heading` / mujoco: PID with preview has the lowest median**" in after
    row = next(line for line in after.splitlines() if line.startswith("| `heading` / mujoco | PID |"))
    assert "| 1 (large) | 0.00195 |" in row  # every run of PID with preview now lower

    def calm_current(r: dict) -> None:  # the heading MPCs halve their fitness under current
        if r["study"].endswith("heading") and r["controller"].startswith("mpc_"):
            r["current"] = str(float(r["nominal"]) / 2)

    _edit_csv(dst / "controllers_fair" / "robustness" / "robustness.csv", calm_current)
    after = render_block(PAGES["controllers_fair"], dst)
    assert "| MPC (10) | -50.0 % (-50.0 % to -50.0 %) |" in after
    assert "nominal to `current`**: the least degradation is MPC's (-50.0 % median)" in after
    (dst / "controllers_fair" / "runs.csv").unlink()
    assert "has no per-run rows" in render_block(PAGES["controllers_fair"], dst)


def test_fair_run_rows_are_written_from_the_run_records(tmp_path: Path) -> None:
    import csv
    import json

    from auv_mj.report.pages.controllers_fair_runs import COLUMNS, write_run_rows

    variant = tmp_path / "heading_linear_pid"
    (variant / "runs" / "cmaes").mkdir(parents=True)
    (variant / "summary.json").write_text(json.dumps(
        {"scenario": "heading", "speed": 5.0, "plant": "linear"}))
    for i, fit in enumerate((3.5, None)):
        (variant / "runs" / "cmaes" / f"run_00{i}.json").write_text(json.dumps(
            {"algorithm": "cmaes", "run": i, "seed": 7 + i, "best_fitness": fit, "nfev": 200,
             "best_controller": {"family": "pid"}}))
    out = write_run_rows(tmp_path, tmp_path / "runs.csv")
    with out.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == list(COLUMNS)
    assert [(r["family"], r["run"], r["seed"], r["best_fitness"]) for r in rows] == [
        ("pid", "0", "7", "3.5"), ("pid", "1", "8", "")]
    with pytest.raises(InputError, match="no run records"):
        write_run_rows(tmp_path / "heading_linear_pid" / "runs", tmp_path / "x.csv")
