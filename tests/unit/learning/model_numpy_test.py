"""Saved affordance models read as a user would, with NumPy and nothing of affordflow: the
manifest, every array (np.load), its shape and CRC-32, and the predictions recomputed from the
arrays by an independent NumPy implementation of the two architectures, compared with
`affordflow predict --json`.

Usage: model_numpy_test.py path/to/affordflow   (run with Debian's python3, which has NumPy)
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import zlib

try:
    import numpy as np
except ImportError:
    print("SKIP: NumPy is not installed (Debian: python3-numpy; tools/install_deps.sh installs it)")
    sys.exit(77)

AF = sys.argv[1]


def run(*args):
    r = subprocess.run([AF, *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"FAIL: {' '.join(args)}: exit {r.returncode}\n{r.stderr}")
    return r.stdout


def positions(shape):
    rows, cols, lattice = shape["rows"], shape["cols"], shape["lattice"]
    p = []
    for r in range(rows):
        for c in range(cols):
            if lattice == "hexagonal":
                p.append((c + 0.5 * (r % 2), r * math.sqrt(3) / 2))
            else:
                p.append((c, r))
    return np.array(p)


def bmu(prototypes, x):
    return np.argmin(((prototypes[None, :, :] - x[:, None, :]) ** 2).sum(axis=2), axis=1)


def grnn(inputs, targets, sigma, q):
    d2 = ((q[:, None, :] - inputs[None, :, :]) ** 2).sum(axis=2)
    w = np.exp(-(d2 - d2.min(axis=1, keepdims=True)) / (2 * sigma * sigma))
    return (w @ targets) / w.sum(axis=1, keepdims=True)


def load(model_dir):
    m = json.load(open(os.path.join(model_dir, "model.json")))
    assert m["format"] == "affordflow-affordance-model" and m["version"] == 1, m["format"]
    arrays = {}
    for name, a in m["arrays"].items():
        path = os.path.join(model_dir, a["file"])
        data = open(path, "rb").read()
        assert zlib.crc32(data) == a["crc32"], f"{path}: crc32"
        arrays[name] = np.load(path)
        assert list(arrays[name].shape) == a["shape"], f"{path}: shape"
        assert arrays[name].dtype == np.float64
    return m, arrays


def predict_som_grnn(m, a, x):
    s = m["som_grnn"]
    assert a["tool_pose_som"].shape == (s["tool_pose_som"]["rows"] * s["tool_pose_som"]["cols"],
                                        m["features"]["dim"])
    q = positions(s["tool_pose_som"])[bmu(a["tool_pose_som"], x)]
    coords = grnn(a["grnn_inputs"], a["grnn_targets"], s["sigma"], q)
    units = bmu(positions(s["affordance_som"]), coords)
    return a["affordance_som"][units]


def predict_multi_model(m, a, x):
    mm = m["multi_model"]
    assert mm["variant"] == "oriented"
    theta = np.array(m["action"]["values"])[:, None] / a["input_scale"][0, 0]
    cats = a["unit_category"][0].astype(int)[bmu(a["som"], x)]
    out = []
    for c in cats:
        if mm["categories"][c] is None:
            out.append(a["fallback"][0])
            continue
        g = f"grnn_{c}"
        out.append(grnn(a[g + "_inputs"], a[g + "_targets"], mm["categories"][c]["sigma"],
                        theta)[:, 0])
    return np.array(out)


def main():
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        run("learn", "--write-synthetic", f"{tmp}/syn", "--features", "BALAN")
        trials = f"{tmp}/syn/trials.csv"
        for method, predict in (("som-grnn", predict_som_grnn),
                                ("multi-model", predict_multi_model)):
            models = f"{tmp}/{method}"
            run("learn", "--dataset", f"{tmp}/syn", "--method", method, "--som", "6x8",
                "--epochs", "20", "--runs", "2", "--split", "RAND", "--no-action-selection",
                "--save-model", models)
            m, a = load(f"{models}/BALAN")
            header = open(trials).readline().strip().split(",")
            cols = [header.index(f"BALAN_{i}") for i in range(m["features"]["dim"])]
            x = np.loadtxt(trials, delimiter=",", skiprows=1, usecols=cols, ndmin=2)
            ours = predict(m, a, x)
            out = json.loads(run("predict", "--model", f"{models}/BALAN", "--features", trials,
                                 "--json"))
            theirs = np.array([p["effects"] for p in out["predictions"]])
            assert theirs.shape == ours.shape, (theirs.shape, ours.shape)
            # Prediction rows are SOM prototypes or GRNN outputs: equal up to the rounding of
            # float64 sums done in another order (and the C++ BMU search's float32 distances,
            # which may pick the other of two near-equidistant units).
            close = np.all(np.abs(theirs - ours) <= 1e-9, axis=1)
            print(f"{method}: {close.sum()} of {len(close)} predictions agree with NumPy "
                  f"(largest difference {np.abs(theirs - ours).max():.3g} m)")
            if close.mean() < 0.99:
                print(f"FAIL {method}: fewer than 99 % of the predictions agree")
                failures += 1
            best = np.array([p["best_action"] for p in out["predictions"]])
            want = np.array(m["action"]["values"])[np.argmax(theirs, axis=1)]
            if not np.array_equal(best, want):
                print(f"FAIL {method}: best_action is not the argmax of the effects")
                failures += 1
    sys.exit(1 if failures else 0)


main()
