"""The examples of examples/python on a main-experiment run directory (CTest's python_examples
test gives the main experiment test's run, AFFORDFLOW_EXAMPLE_RUN)."""
import json
import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
RUN = os.environ.get("AFFORDFLOW_EXAMPLE_RUN", "")


@pytest.fixture(scope="module")
def run_dir():
    assert RUN and (pathlib.Path(RUN) / "results.json").is_file(), (
        f"AFFORDFLOW_EXAMPLE_RUN={RUN!r} is not a main-experiment run directory")
    return pathlib.Path(RUN)


def example(name, *args):
    p = subprocess.run([sys.executable, str(ROOT / "examples/python" / name), *map(str, args)],
                       capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_predict_new_tool_predicts_eight_finite_effects_and_plots_them(run_dir, tmp_path):
    png = tmp_path / "vectors.png"
    out = example("predict_new_tool.py", run_dir, "--plot", png)
    print(out)
    rows = re.findall(r"^\s+(\d+)\s+(-?\d+\.\d+)\s+(-?\d+\.\d+)$", out, re.M)
    assert [int(r[0]) for r in rows] == [0, 45, 90, 135, 180, 225, 270, 315]
    predicted = [float(r[1]) for r in rows]
    assert all(-50 < p < 50 for p in predicted) and len(set(predicted)) > 1
    assert "best drag:" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_sklearn_comparison_uses_the_experiments_splits_and_reports_both(run_dir):
    out = example("sklearn_vs_grnn.py", run_dir, "--runs", 8)
    print(out)
    grnn = json.loads((run_dir / "results.json").read_text())["splits"]["RAND"]["BALAN"]
    m = re.search(r"^SOM \+ GRNN \(affordflow\)\s+([\d.]+)\s+([\d.]+)\s+(-?[\d.]+)", out, re.M)
    assert m and abs(float(m.group(3)) - grnn["pi_pct"]) < 0.05
    m = re.search(r"^scikit-learn knn\s+([\d.]+)\s+([\d.]+)\s+(-?[\d.]+)$", out, re.M)
    assert m, out
    mae, mae_bl, pi = map(float, m.groups())
    assert 0 < mae < mae_bl  # a learned regressor beats its shuffled-pairing baseline
    assert abs(pi - 100 * (mae_bl - mae) / mae_bl) < 0.1
