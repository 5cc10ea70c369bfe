#!/usr/bin/python3
"""The figures docs/experiments.md quotes about a main-experiment run, from its files.

usage: dataset_figures.py [--effect-noise METRES] RUN_DIR [RUN_DIR ...]

--effect-noise adds Gaussian noise of that standard deviation to every effect (absolute value
taken, seed 7) before the 1-NN and ceiling figures: a stand-in for a world whose trials repeat
less well.

For each run directory (written by `affordflow run graphs/experiments/drag_affordances.yaml`):
- feature spread: per preset, the mean squared distance of a tool-pose's trial vectors from
  their mean (within) over that of the tool-pose means from theirs (between);
- effect spread between the trials of one tool-pose and drag direction (drag_trials.csv): the
  median standard deviation per family, and the median coefficient of variation where the drag
  moves the object more than 1 cm;
- what the head camera's measurement adds: median and maximum of effect_error_mm;
- how alike siblings act: the mean absolute difference (over the drag directions) between a
  tool-pose's mean affordance vector and that of its nearest sibling (same family and grasp),
  beside the mean absolute deviation of its own trials from that mean;
- a memorising regressor: 1-nearest-neighbour in feature space, MAE and PI (against a random
  training trial's effects) for RAND (4 folds x 5 partitions) and 1OUT (every tool out), the
  gap the features and tools allow whatever the learner;
- the ceiling of the world: each test trial predicted by the mean of the training trials of its
  own tool-pose (RAND: the best any learner can do that knows the tool-pose exactly) or of its
  family in the same grasp (1OUT: one that knows the family and grasp of the held-out tool), with
  the same splits and baseline as the 1-NN.
Needs numpy. Deterministic (seeded).
"""
import collections
import csv
import statistics
import sys

import numpy as np


def load_dataset(run):
    rows = list(csv.DictReader(open(run + "/dataset/trials.csv")))
    k = len([c for c in rows[0] if c.startswith("eff_")])
    eff = np.array([[float(r[f"eff_{i}"]) for i in range(k)] for r in rows])
    return rows, eff


def preset_matrix(rows, preset):
    cols = [c for c in rows[0] if c.startswith(preset + "_") and c[len(preset) + 1:].isdigit()]
    cols.sort(key=lambda c: int(c.rsplit("_", 1)[1]))
    return np.array([[float(r[c]) for c in cols] for r in rows])


def feature_spread(rows, presets):
    groups = collections.defaultdict(list)
    for i, r in enumerate(rows):
        groups[(r["tool"], r["phi"], r["delta"])].append(i)
    out = []
    for preset in presets:
        x = preset_matrix(rows, preset)
        within = np.mean([np.mean(np.sum((x[g] - x[g].mean(0)) ** 2, 1)) for g in groups.values()])
        means = np.array([x[g].mean(0) for g in groups.values()])
        between = np.mean(np.sum((means - means.mean(0)) ** 2, 1))
        out.append(f"{preset} {within / between:.2f}")
    return "feature variance within / between tool-poses: " + ", ".join(out)


def effect_spread(run):
    rows = list(csv.DictReader(open(run + "/drag_trials.csv")))
    g = collections.defaultdict(list)
    for r in rows:
        g[(r["family"], r["tool"], r["phi_deg"], r["param"])].append(float(r["effect_m"]))
    fam = collections.defaultdict(lambda: ([], []))
    for (f, *_), e in g.items():
        if len(e) < 2:
            continue
        sd, m = statistics.stdev(e), statistics.mean(e)
        fam[f][0].append(sd)
        if m > 0.01:
            fam[f][1].append(sd / m)
    parts = [f"{f} {1000 * statistics.median(sd):.1f} mm / {100 * statistics.median(cv):.1f} %"
             for f, (sd, cv) in sorted(fam.items())]
    allsd = [x for v in fam.values() for x in v[0]]
    allcv = [x for v in fam.values() for x in v[1]]
    lines = [f"effect spread (median std / CV): all {1000 * statistics.median(allsd):.1f} mm / "
             f"{100 * statistics.median(allcv):.1f} %; " + ", ".join(parts)]
    if rows and "effect_error_mm" in rows[0]:
        err = [float(r["effect_error_mm"]) for r in rows if r["feasible"] == "1"]
        seen = sum(r["object_seen"] == "1" for r in rows)
        lines.append(f"seen effect error: median {statistics.median(err):.2f} mm, max "
                     f"{max(err):.2f} mm; object seen in {seen} of {len(rows)} drags")
    return lines


def siblings(rows, eff):
    by = collections.defaultdict(list)
    for i, r in enumerate(rows):
        by[(r["family"], r["phi"], r["delta"], r["tool"])].append(i)
    means = {k: eff[v].mean(0) for k, v in by.items()}
    trial = np.mean([np.abs(eff[v] - eff[v].mean(0)).mean() for v in by.values()])
    near = []
    for (fam, phi, delta, tool), m in means.items():
        d = [np.abs(m - m2).mean() for (f2, p2, d2, t2), m2 in means.items()
             if f2 == fam and p2 == phi and d2 == delta and t2 != tool]
        if d:
            near.append(min(d))
    return (f"siblings: nearest sibling's mean affordance vector {100 * np.mean(near):.2f} cm "
            f"away (median {100 * np.median(near):.2f}), a tool-pose's own trials "
            f"{100 * trial:.2f} cm from their mean")


def splits_mae(rows, eff, rand_predict, out_predict):
    """MAE and PI of a predictor over RAND (4 folds x 5 partitions) and 1OUT (every tool out),
    against a random training trial's effects; each predict(test, train) gives the test rows'
    predicted effects. Returns ((RAND MAE, PI), (1OUT MAE, PI)) in cm and %."""
    tools = np.array([r["tool"] for r in rows])
    n = len(rows)
    idx = np.arange(n)
    rng = np.random.default_rng(1)

    def score(test, train, predict):
        mae = np.abs(eff[test] - predict(test, train)).mean()
        return mae, np.abs(eff[test] - eff[rng.choice(train, len(test))]).mean()

    rand = []
    for _ in range(5):
        for fold in np.array_split(rng.permutation(n), 4):
            rand.append(score(fold, np.setdiff1d(idx, fold), rand_predict))
    out_ = [score(idx[tools == t], idx[tools != t], out_predict) for t in np.unique(tools)]
    (rm, rb), (om, ob) = np.mean(rand, 0), np.mean(out_, 0)
    return (100 * rm, 100 * (rb - rm) / rb), (100 * om, 100 * (ob - om) / ob)


def nearest_neighbour(rows, eff, presets):
    out = []
    for preset in presets:
        x = preset_matrix(rows, preset)
        sq = (x ** 2).sum(1)
        dist = sq[:, None] + sq[None, :] - 2 * x @ x.T

        def predict(test, train):
            return eff[train[dist[np.ix_(test, train)].argmin(1)]]

        (rm, rp), (om, op) = splits_mae(rows, eff, predict, predict)
        out.append(f"{preset} RAND {rm:.2f} cm (PI {rp:.1f}), 1OUT {om:.2f} cm (PI {op:.1f})")
    return "1-NN: " + "; ".join(out)


def ceiling(rows, eff):
    pose = np.array([f"{r['tool']}|{r['phi']}|{r['delta']}" for r in rows])
    famgrasp = np.array([f"{r['family']}|{r['phi']}|{r['delta']}" for r in rows])

    def mean_of(key):
        def predict(test, train):
            pred = np.empty((len(test), eff.shape[1]))
            for j, t in enumerate(test):
                same = train[key[train] == key[t]]
                pred[j] = eff[same].mean(0) if len(same) else eff[train].mean(0)
            return pred
        return predict

    (rm, rp), (om, op) = splits_mae(rows, eff, mean_of(pose), mean_of(famgrasp))
    return (f"ceiling: RAND tool-pose mean {rm:.2f} cm (PI {rp:.1f}), "
            f"1OUT family-and-grasp mean {om:.2f} cm (PI {op:.1f})")


def main():
    args = sys.argv[1:]
    noise = 0.0
    if len(args) >= 2 and args[0] == "--effect-noise":
        noise, args = float(args[1]), args[2:]
    if not args:
        sys.exit(__doc__)
    for run in args:
        rows, eff = load_dataset(run)
        if noise > 0:
            eff = np.abs(eff + np.random.default_rng(7).normal(0, noise, eff.shape))
            print(f"(effects with Gaussian noise of {100 * noise:g} cm)")
        presets = [p for p in ("BALAN", "EGI", "OCCUP") if p + "_0" in rows[0]]
        print(f"## {run}")
        print(feature_spread(rows, presets))
        for line in effect_spread(run):
            print(line)
        print(siblings(rows, eff))
        print(nearest_neighbour(rows, eff, presets))
        print(ceiling(rows, eff))


if __name__ == "__main__":
    main()
