#!/usr/bin/python3
"""Per-family spread tables from descriptors.csv (written by measure.py).

usage: stats.py [descriptors.csv] [label_of_second_library]
Prints markdown: per family, per descriptor mean / std / CV for the thesis and the other library,
then a summary table: mean CV over the family's size descriptors, std of its angles, and the
normalised mean pairwise distance D (below).

D: every size descriptor of the family's set is divided by the thesis's family mean of it (the
same scale for both libraries: the thesis is the reference), the ~ offsets (bends) by a fixed
10 mm, and angles are taken in radians (1 rad ~ a 100 % change).  D = mean over the 45 pairs of tools of the RMS over
descriptors of the difference of the scaled values: "two tools of the family differ by D (as a
fraction) per descriptor".
"""
import csv
import itertools
import math
import sys

import numpy as np

# the descriptors that matter for each family; angles (degrees) are marked with a *, offsets
# whose mean is ~0 for a straight tool (so a CV means nothing) with a ~: neither enters the
# mean CV; both enter D (angles in radians, offsets scaled by the pooled mean like the sizes)
FAMILY_KEYS = {
    'hoe': ['total_len', 'handle_len', 'shaft_hw', 'reach_x', 'eff_z', 'tip_rise', '*tip_angle'],
    'hook': ['total_len', 'handle_len', 'shaft_hw', 'reach_x', 'back_x', 'tip_rise', 'eff_y',
             'eff_z', '~bend_max', '*tip_angle'],
    'rake': ['total_len', 'handle_len', 'shaft_hw', 'reach_x', 'eff_z', 'eff_y', 'tine_len',
             'tines', '*tip_angle'],
    'shovel': ['total_len', 'handle_len', 'shaft_hw', 'eff_y', 'eff_z', 'reach_x', '*lean'],
    'stick': ['total_len', 'shaft_hw', 'grip_hw', '~bend_max', '~bend_rms'],
}
OFFSET_SCALE = 10.0  # mm: the scale of the ~ descriptors in D (about a handle's thickness)
NOTES = {
    'total_len': 'total length along -Y (mm)', 'handle_len': 'thin-bar handle length (mm)',
    'shaft_hw': 'handle (shaft) half width (mm)', 'grip_hw': 'grip half width, top 20 mm (mm)',
    'reach_x': 'effector reach along +X (mm)', 'back_x': 'effector extent behind the axis, -X (mm)',
    'eff_y': 'effector extent along Y (mm)', 'eff_z': 'effector width along Z (mm)',
    'tip_rise': 'Y extent of the far 12 mm in X (barb / blade thickness, mm)',
    'tip_angle': 'effector direction in XY (deg)', 'lean': 'blade forward lean (deg)',
    'bend_max': 'max centre-line deviation from straight (mm)',
    'bend_rms': 'rms centre-line deviation (mm)', 'tines': 'tine count (1 = plate)',
    'tine_len': 'tine length (mm)',
}


def load(path):
    rows = list(csv.DictReader(open(path)))
    libs = {}
    for r in rows:
        libs.setdefault(r['library'], {}).setdefault(r['family'], []).append(r)
    return libs


def arr(rows, k):
    return np.array([float(r[k]) for r in rows])


def summary(rows_a, rows_b, keys):
    """(mean CV a, mean CV b, angle std a, angle std b, D a, D b)."""
    size = [k.lstrip('~') for k in keys if not k.startswith('*')]
    ang = [k[1:] for k in keys if k.startswith('*')]
    cvk = [k for k in keys if k[0] not in '*~']
    cv = []
    for rows in (rows_a, rows_b):
        c = [arr(rows, k).std(ddof=1) / max(abs(arr(rows, k).mean()), 1e-9) for k in cvk]
        cv.append(float(np.mean(c)))
    astd = [float(np.mean([arr(rows, k).std(ddof=1) for k in ang])) if ang else float('nan')
            for rows in (rows_a, rows_b)]
    offs = [k[1:] for k in keys if k.startswith('~')]
    scale = {k: (OFFSET_SCALE if k in offs else max(abs(arr(rows_a, k).mean()), 1e-9))
             for k in size}
    ds = []
    for rows in (rows_a, rows_b):
        v = np.array([[float(r[k]) / scale[k] for k in size] +
                      [math.radians(float(r[k])) for k in ang] for r in rows])
        ds.append(float(np.mean([math.sqrt(np.mean((v[i] - v[j]) ** 2))
                                 for i, j in itertools.combinations(range(len(v)), 2)])))
    return cv[0], cv[1], astd[0], astd[1], ds[0], ds[1]


def main():
    if len(sys.argv) < 2:
        sys.exit('usage: stats.py DESCRIPTORS.csv [LABEL]')
    path = sys.argv[1]
    libs = load(path)
    other = [k for k in libs if k != 'thesis'][0]
    label = sys.argv[2] if len(sys.argv) > 2 else other
    out = []
    summ = []
    for fam, keys in FAMILY_KEYS.items():
        a, b = libs['thesis'][fam], libs[other][fam]
        out.append(f'\n#### {fam}\n')
        out.append(f'| descriptor | thesis mean | thesis std | thesis CV | {label} mean | '
                   f'{label} std | {label} CV |')
        out.append('|---|---:|---:|---:|---:|---:|---:|')
        for k in keys:
            kk = k.lstrip('*~')
            cells = []
            for rows in (a, b):
                x = arr(rows, kk)
                cv = '—' if k[0] in '*~' else f'{x.std(ddof=1) / max(abs(x.mean()), 1e-9):.2f}'
                cells += [f'{x.mean():.1f}', f'{x.std(ddof=1):.1f}', cv]
            out.append(f'| {kk} ({NOTES[kk]}) | ' + ' | '.join(cells) + ' |')
        summ.append((fam,) + summary(a, b, keys))
    print(f'### Summary (thesis vs {label})\n')
    print(f'| family | mean CV thesis | mean CV {label} | angle std thesis (deg) | '
          f'angle std {label} (deg) | D thesis | D {label} | D ratio {label}/thesis |')
    print('|---|---:|---:|---:|---:|---:|---:|---:|')
    for fam, ca, cb, aa, ab, da, db in summ:
        fa = '—' if math.isnan(aa) else f'{aa:.1f}'
        fb = '—' if math.isnan(ab) else f'{ab:.1f}'
        print(f'| {fam} | {ca:.3f} | {cb:.3f} | {fa} | {fb} | {da:.3f} | {db:.3f} | {db / da:.2f} |')
    print('\n### Per-descriptor tables')
    print('\n'.join(out))


if __name__ == '__main__':
    main()
