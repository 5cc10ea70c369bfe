# python3 run_mm.py DATASET FEATURES(BALAN|BALAN_CANON) INPUTS(theta|phi|grasp) [kmax] [scale] [som RxC] [runs] [seed]
import sys, time, json
from mm import *
a = sys.argv[1:]
ds, P, inputs = a[0], a[1], a[2]
kr = a[3] if len(a) > 3 else '12'
kmin, kmax = (int(kr.split(':')[0]), int(kr.split(':')[1])) if ':' in kr else (2, int(kr))
scale = a[4] if len(a) > 4 else 'std'
shape = tuple(int(x) for x in a[5].split('x')) if len(a) > 5 else (8, 10)
runs = int(a[6]) if len(a) > 6 else 20
seed = int(a[7]) if len(a) > 7 else 1
hdr, rows, info, arr, cols = load(ds)
t = time.time()
r = evaluate(arr[P], arr['eff'], info, inputs, kmax, shape, runs, seed, scale, kmin=kmin)
print('%s %s %s k=%s scale=%s som=%s runs=%d seed=%d: %s  (%.0fs)' % (ds.split('/')[-1], P, inputs, kr, scale, 'x'.join(map(str, shape)), runs, seed, fmt(r), time.time()-t), flush=True)
