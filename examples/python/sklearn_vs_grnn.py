"""A scikit-learn regressor against the thesis's SOM + GRNN, on the same data and splits.

Reads the main experiment's dataset and results (`tools/run.sh` writes both into
runs/drag_affordances-DATE-TIME/), rebuilds the experiment's own RAND splits (the same seed, runs
and folds, so the same test trials), and trains a scikit-learn regressor on each split's
training trials: their OMS-EGI vectors in, the 8 drag effects out. Like the experiment, it scores
each model against a baseline of the same kind trained on shuffled pairings (features of one
trial, effects of another), and reports the percentage improvement PI = (MAE_BL - MAE) / MAE_BL
beside the GRNN's PI from results.json.

Usage (from the project root):
  PYTHONPATH=build/python python3 examples/python/sklearn_vs_grnn.py RUN_DIR [--preset BALAN]
      [--runs N] [--model knn|ridge|forest]
"""
import argparse
import json
import pathlib
import re

import numpy as np

import affordflow as af

ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("run", help="a run directory of graphs/experiments/drag_affordances.yaml")
ap.add_argument("--preset", default="BALAN", help="feature preset (BALAN, EGI, OCCUP)")
ap.add_argument("--runs", type=int, default=0,
                help="RAND splits to evaluate (default: the experiment's own number)")
ap.add_argument("--model", default="knn", choices=["knn", "ridge", "forest"])
args = ap.parse_args()

from sklearn.ensemble import RandomForestRegressor  # noqa: E402  (after argparse: --help is fast)
from sklearn.linear_model import Ridge  # noqa: E402
from sklearn.neighbors import KNeighborsRegressor  # noqa: E402
from sklearn.pipeline import make_pipeline  # noqa: E402
from sklearn.preprocessing import StandardScaler  # noqa: E402

run = pathlib.Path(args.run)
results = json.loads((run / "results.json").read_text())
grnn = results["splits"]["RAND"][args.preset]
# The experiment's folds, from the resolved graph (the learning node's `folds`, default 4).
m = re.search(r"^\s+folds: (\d+)$", (run / "graph.resolved.yaml").read_text(), re.M)
folds = int(m.group(1)) if m else 4
runs = args.runs or grnn["runs"]
seed = results["seed"]

dataset = af.algorithms.load_dataset(str(run / "dataset"))
X = dataset.features[args.preset]  # (trials, D)
Y = dataset.effects                # (trials, 8), metres
splits = af.algorithms.make_splits(dataset, "RAND", runs=grnn["runs"], folds=folds, seed=seed)[:runs]


def regressor():
    if args.model == "knn":
        return make_pipeline(StandardScaler(), KNeighborsRegressor(n_neighbors=10))
    if args.model == "ridge":
        return make_pipeline(StandardScaler(), Ridge(alpha=10.0))
    return RandomForestRegressor(n_estimators=50, random_state=seed, n_jobs=1)


rng = np.random.default_rng(seed)
mae, mae_bl = [], []
for s in splits:
    train, test = s["train"], s["test"]
    fit = regressor().fit(X[train], Y[train])
    mae.append(100 * np.mean(np.abs(fit.predict(X[test]) - Y[test])))
    shuffled = rng.permutation(train)  # features of one trial, effects of another
    fit_bl = regressor().fit(X[train], Y[shuffled])
    mae_bl.append(100 * np.mean(np.abs(fit_bl.predict(X[test]) - Y[test])))

pi = af.algorithms.percentage_improvement(float(np.mean(mae)), float(np.mean(mae_bl)))
print(f"{len(dataset)} trials, {args.preset} ({X.shape[1]} values), {len(splits)} RAND splits "
      f"({folds} folds, seed {seed})")
print(f"{'model':24s} {'MAE (cm)':>9s} {'MAE_BL (cm)':>12s} {'PI (%)':>7s}")
print(f"{'SOM + GRNN (affordflow)':24s} {grnn['mae_cm']:9.2f} {grnn['mae_bl_cm']:12.2f} "
      f"{grnn['pi_pct']:7.1f}   ({grnn['runs']} splits)")
print(f"{'scikit-learn ' + args.model:24s} {np.mean(mae):9.2f} {np.mean(mae_bl):12.2f} {pi:7.1f}")
