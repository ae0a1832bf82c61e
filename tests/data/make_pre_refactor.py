"""Write the numbers of a tiny experiment, a tiny robustness study and a speed-family study
(serial backend), and numeric linear models, to a JSON: ``python tests/data/make_pre_refactor.py
OUT.json`` from the repository root. ``tests/data/pre_refactor_b25f8e4.json`` is what this wrote at
commit b25f8e4 (before the study layer); tests/test_study.py compares the current code to it."""

import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests/

import test_robustness as tr  # noqa: E402
from experiment.conftest import TINY as EXPERIMENT  # noqa: E402

from auv_mj.experiment.config import load_config  # noqa: E402
from auv_mj.experiment.runner import run_experiment  # noqa: E402
from auv_mj.linear import numeric_model  # noqa: E402
from auv_mj.robustness import run_robustness  # noqa: E402
from auv_mj.vehicle.constants import NPS_AUV_II  # noqa: E402

RUN_KEYS = ("algorithm", "run", "seed", "best_x", "best_fitness", "nominal_fitness", "nfev",
            "config_hash", "metrics")


def robustness_runs(study: Path, out: Path) -> list[dict]:
    root = run_robustness(study, out, backend="serial", progress=False)
    runs = json.loads((root / "runs.json").read_text())["runs"]
    for r in runs:
        r.pop("wall_time_s")
    return runs


def main(target: str) -> None:
    tmp = Path(tempfile.mkdtemp())
    (tmp / "tiny.yaml").write_text(EXPERIMENT)
    (cfg,) = load_config(tmp / "tiny.yaml")
    root = run_experiment(cfg, tmp / "exp", backend="serial", progress=False)
    runs = []
    for path in sorted((root / "runs").glob("*/run_*.json")):
        record = json.loads(path.read_text())
        runs.append({k: record[k] for k in RUN_KEYS})
    baseline = json.loads((root / "baseline.json").read_text())["fitness"]
    rob = robustness_runs(tr.tiny(tmp, outputs=False), tmp / "rob")
    # a speed family with the vehicle's own propeller limit: the rpm auto-raise of the perturbations
    text = (tr.TINY.replace("plant: {rpm_limit: 4500}\n", "").replace("OUTPUTS", "false")
            .replace("spread: 0.2, samples: 2}", "spread: 0.4, samples: 3}")
            .replace("preset: heading,", "preset: heading_design,")
            .replace("preset: depth_feasible,", "preset: depth_design,"))
    speed = robustness_runs(tr.write(tmp, text, "s2.yaml"), tmp / "rob2")
    models = {f"{plane}_{u}": [m.tolist() for m in numeric_model(plane, NPS_AUV_II, u)]
              for plane in ("steering", "diving") for u in (1.8288, 2.5)}
    Path(target).write_text(json.dumps({"experiment": runs, "baseline": baseline,
                                        "robustness": rob, "robustness_speed": speed,
                                        "numeric_model": models}))


if __name__ == "__main__":
    main(sys.argv[1])
