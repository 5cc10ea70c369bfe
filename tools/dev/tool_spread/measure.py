#!/usr/bin/python3
"""Shape descriptors of tool point clouds in the canonical hand frame.

Frame: handle base at the origin, handle along -Y, effector towards +X, Z = width.
Every descriptor is computed from the points only (no model parameters), so thesis clouds and
procedural exports are measured identically.  Lengths are in mm, angles in degrees.

  total_len   -min(y)                                   whole tool along -Y
  handle_len  -y_end: the handle is the run of 3 mm Y-slices, from y = 0 down, whose X and Z
              extents both stay <= grip width + 6 mm ("a thin bar"); y_end is its lower end
  grip_hw     half width of the top 20 mm of the handle (max of X/Z extent / 2)
  shaft_hw    median half width ((X ext + Z ext)/4) of the lower half of the handle
  bend_max    max distance of the handle's slice centres (bbox centres in XZ, 5-slice running
  bend_rms    median) from their least-squares straight line (rms alike): bent / wavy handles
              and sticks (a step between grip and shaft also counts)
  reach_x     max x of the effector (points with y < y_end)
  back_x      -min x of the effector (how far it curls behind the handle axis)
  eff_y       y_end - min(y): effector extent along Y
  eff_z       Z extent of the effector
  tip_rise    Y extent of the effector points with x >= reach_x - 12 mm (hook barb, rake/hoe
              thickness at the tip)
  tip_angle   atan2(min y of the far band - y_root, reach_x), y_root = min y of the points
              within the handle column (|x| <= shaft_hw + 3 mm): the effector's main direction
              in XY (0 = straight along +X, > 0 = rising towards the hand)
  lean        atan2(mean x of the lowest 5 mm, eff_y): forward lean of a Y-directed blade
  tines       number of separate runs along Z (split at gaps > 3.5 mm) of the effector
              points in the band reach_x - 15 mm .. reach_x - 3 mm (1 = a solid plate)
  tine_len    how far back from reach_x (1 mm steps, 3 mm bands) the effector's Z coverage
              stays below 80 % of eff_z: the length of the tines (0 for a solid plate)
"""
import glob
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pcdio import load_pcd  # noqa: E402

SLICE = 3.0  # mm


def slices(p, y_top=0.0, y_bot=None):
    """Yield (y_upper, points) for 3 mm slices from y_top downwards."""
    y_bot = p[:, 1].min() if y_bot is None else y_bot
    y = y_top + 1e-6
    while y > y_bot:
        m = (p[:, 1] <= y) & (p[:, 1] > y - SLICE)
        yield y, p[m]
        y -= SLICE


def describe(path):
    p = load_pcd(path) * 1000.0  # mm
    d = {}
    ymin = p[:, 1].min()
    d['total_len'] = -ymin
    # grip: top 20 mm
    top = p[p[:, 1] > -20]
    gw = max(np.ptp(top[:, 0]), np.ptp(top[:, 2]))
    d['grip_hw'] = gw / 2
    limit = gw + 6.0
    # handle run
    y_end = ymin
    bar = []  # (y_mid, cx, cz, hw)
    for y, q in slices(p):
        if len(q) == 0:
            continue
        wx, wz = np.ptp(q[:, 0]), np.ptp(q[:, 2])
        if wx > limit or wz > limit:
            y_end = y
            break
        bar.append((y - SLICE / 2, (q[:, 0].max() + q[:, 0].min()) / 2,
                    (q[:, 2].max() + q[:, 2].min()) / 2, (wx + wz) / 4))
    bar = np.array(bar)
    d['handle_len'] = -y_end
    # slice centres are bbox centres: a slice whose sampled points miss a face is off-centre,
    # so smooth the centre line with a 5-slice running median before fitting the line
    for c in (1, 2):
        v = bar[:, c].copy()
        bar[:, c] = [np.median(v[max(0, i - 2):i + 3]) for i in range(len(v))]
    lower = bar[bar[:, 0] < y_end / 2]
    d['shaft_hw'] = float(np.median(lower[:, 3])) if len(lower) else float(np.median(bar[:, 3]))
    # straightness of the handle centre line
    A = np.c_[np.ones(len(bar)), bar[:, 0]]
    rx = bar[:, 1] - A @ np.linalg.lstsq(A, bar[:, 1], rcond=None)[0]
    rz = bar[:, 2] - A @ np.linalg.lstsq(A, bar[:, 2], rcond=None)[0]
    r = np.hypot(rx, rz)
    d['bend_max'] = r.max()
    d['bend_rms'] = math.sqrt((r ** 2).mean())
    # effector
    e = p[p[:, 1] < y_end]
    if len(e) < 10:  # a plain stick: no effector
        for k in ('reach_x', 'back_x', 'eff_y', 'eff_z', 'tip_rise', 'tip_angle', 'lean'):
            d[k] = 0.0
        d['tines'] = 0
        d['tine_len'] = 0.0
        return d
    d['reach_x'] = e[:, 0].max()
    d['back_x'] = -e[:, 0].min()
    d['eff_y'] = y_end - e[:, 1].min()
    d['eff_z'] = np.ptp(e[:, 2])
    far = e[e[:, 0] >= d['reach_x'] - 12]
    d['tip_rise'] = np.ptp(far[:, 1])
    col = p[np.abs(p[:, 0]) <= d['shaft_hw'] + 3]
    y_root = col[:, 1].min()
    d['tip_angle'] = math.degrees(math.atan2(far[:, 1].min() - y_root, d['reach_x']))
    low = e[e[:, 1] <= e[:, 1].min() + 5]
    d['lean'] = math.degrees(math.atan2(low[:, 0].mean(), max(d['eff_y'], 1e-6)))
    band = e[(e[:, 0] >= d['reach_x'] - 15) & (e[:, 0] <= d['reach_x'] - 3)]
    d['tines'] = runs(band[:, 2])[0] if len(band) else 0
    # tine length: how far back from reach_x the Z coverage of the effector stays below 80 %
    d['tine_len'] = 0.0
    x = d['reach_x'] - 1.5
    while x > -d['back_x']:
        q = e[(e[:, 0] > x - 1.5) & (e[:, 0] <= x + 1.5)]
        if len(q) and runs(q[:, 2])[1] >= 0.8 * d['eff_z']:
            break
        x -= 1.0
    d['tine_len'] = d['reach_x'] - x
    return d


def runs(z, gap=3.5):
    """(number of runs, covered length) of 1-D samples split at gaps > `gap` mm."""
    z = np.sort(z)
    cuts = np.where(np.diff(z) > gap)[0]
    starts = np.r_[0, cuts + 1]
    ends = np.r_[cuts, len(z) - 1]
    return len(starts), float(np.sum(z[ends] - z[starts]))


KEYS = ['total_len', 'handle_len', 'grip_hw', 'shaft_hw', 'bend_max', 'bend_rms', 'reach_x',
        'back_x', 'eff_y', 'eff_z', 'tip_rise', 'tip_angle', 'lean', 'tines', 'tine_len']

FAMILIES = [  # (family label, thesis prefix, procedural prefix)
    ('hoe', 'hoe', 'hoe'), ('hook', 'hok', 'hook'), ('rake', 'rak', 'rake'),
    ('shovel', 'sho', 'shovel'), ('stick', 'sti', 'stick')]


def library(directory, prefix):
    return [describe(os.path.join(directory, f'{prefix}{i}.pcd')) for i in range(10)]


if __name__ == '__main__':
    import csv
    if len(sys.argv) != 4:
        sys.exit('usage: measure.py OUT.csv THESIS_CLOUDS_DIR PROCEDURAL_CLOUDS_DIR')
    out, thesis_dir, proc_dir = sys.argv[1:4]
    with open(out, 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['library', 'family', 'tool'] + KEYS)
        for fam, tp, pp in FAMILIES:
            for lib, dr, pre in (('thesis', thesis_dir, tp), ('procedural', proc_dir, pp)):
                for i, d in enumerate(library(dr, pre)):
                    w.writerow([lib, fam, f'{pre}{i}'] + [f'{d[k]:.2f}' for k in KEYS])
    print('wrote', out)
