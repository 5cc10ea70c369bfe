"""Predict what a tool affords from its cloud, with the main experiment's saved model.

Loads the dataset and the BALAN model the main experiment saved (`tools/run.sh` writes both into
runs/drag_affordances-DATE-TIME/), takes a tool the model never saw (hook12: the library has
hook0..9) held in the hand, perceives it as the robot would (five depth views of the simulated
camera, with their noise, merged into a model of the held tool: hand frame, metres), computes the
model's OMS-EGI BALAN vector and predicts the effect of a drag in each of the 8 directions, in
centimetres, beside the mean effect of each direction over the dataset. With matplotlib
installed, it also draws them as a polar plot (the thesis's affordance vectors).

Usage (from the project root):
  PYTHONPATH=build/python python3 examples/python/predict_new_tool.py RUN_DIR [--tool NAME]
      [--phi DEG] [--plot FILE.png]
"""
import argparse
import pathlib
import sys

import numpy as np

import affordflow as af

ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("run", help="a run directory of graphs/experiments/drag_affordances.yaml")
ap.add_argument("--tool", default="hook12",
                help="a tool of the simulator's generator: FAMILY + INDEX (default hook12)")
ap.add_argument("--phi", type=float, default=0.0, help="grasp orientation, degrees (-90, 0, 90)")
ap.add_argument("--plot", help="write the polar plot here (needs matplotlib)")
args = ap.parse_args()

run = pathlib.Path(args.run)
dataset = af.algorithms.load_dataset(str(run / "dataset"))
predictor = af.algorithms.load_model(str(run / "models" / "BALAN"))
print(f"dataset: {len(dataset)} trials of {len(set(dataset.tools))} tools; model: {predictor}")
if args.tool in set(dataset.tools):
    print(f"note: {args.tool} is one of the dataset's tools; the prediction is not for a new tool")

# The tool in the hand with grasp orientation phi, as the robot perceives it: five exploration
# views of the depth camera (noise on), segmented and merged in the hand frame (metres, the
# handle along -Y), as the experiment's `models=reconstructed` does.
tool = af.algorithms.tool(args.tool)
views = af.algorithms.render_views(tool, [0, 1, 2, 3, 4], phi=args.phi)
model = af.algorithms.reconstruct(views)["model"]
truth = tool.oriented_cloud(phi=args.phi)
features = af.algorithms.omsegi(model, preset="BALAN")
print(f"{args.tool} held at phi {args.phi:g} deg: perceived model of {len(model)} points "
      f"(the true surface: {len(truth)}), {features.descriptor} ({len(features)} values)")

predicted = np.asarray(predictor.predict(features))  # metres, one per drag direction
directions = np.asarray(dataset.action_values)          # degrees
mean = dataset.effects.mean(axis=0)
print("direction (deg)  predicted (cm)  dataset mean (cm)")
for d, p, m in zip(directions, predicted, mean):
    print(f"{d:15.0f}  {100 * p:14.2f}  {100 * m:17.2f}")
best = int(np.argmax(predicted))
print(f"best drag: {directions[best]:.0f} deg ({100 * predicted[best]:.1f} cm)")

if args.plot:
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("--plot needs matplotlib (Debian: python3-matplotlib)")
    theta = np.radians(np.append(directions, directions[0]))
    ax = plt.subplot(projection="polar")
    ax.plot(theta, 100 * np.append(predicted, predicted[0]), "o-", label=f"{args.tool} (predicted)")
    ax.plot(theta, 100 * np.append(mean, mean[0]), "--", label="dataset mean")
    ax.set_title("drag effect by direction (cm)")
    ax.legend(loc="lower left", fontsize="small")
    plt.savefig(args.plot, dpi=100, bbox_inches="tight")
    print(f"plot: {args.plot}")
