# python3 make_noisy.py SRC DST SIGMA_CM SEED : effects + N(0, sigma), clipped at 0 (a distance)
import sys, numpy as np
from ds import *
src, dst, s, seed = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
hdr, rows, info, arr, cols = load(src)
rng = np.random.default_rng(seed)
r = [list(x) for x in rows]
for x in r:
    for j in cols['eff']:
        x[j] = repr(max(0.0, float(x[j]) + rng.normal(0, s/100.0)))
save(dst, hdr, r, src)
