# Held-out MAE (cm) of predicting a test tool-pose's affordance vector by the mean vector of the training
# tool-poses in its group (a GRNN with tiny sigma does exactly this), for hand-made groupings.
import sys, numpy as np
from ds import load
from mm import splits
ds = sys.argv[1]
hdr, rows, info, arr, cols = load(ds)
E = arr['eff']*100; fam = np.array(info['family']); phi = info['phi']; delta = info['delta']; tool = np.array(info['tool'])
def keyed(*ks): return np.array(['|'.join(map(str, t)) for t in zip(*ks)])
groupings = {
 'none (global mean)': keyed(np.zeros(len(E))),
 'phi': keyed(phi),
 'phi+delta': keyed(phi, delta),
 'family': keyed(fam),
 'family+phi (15, ideal oriented)': keyed(fam, phi),
 'family+phi+delta (45, ideal canonical)': keyed(fam, phi, delta),
}
if len(sys.argv) > 2:  # extra: categories file (tool-pose -> category) e.g. from a saved model
    pass
for kind in ('RAND', '1OUT'):
    sp = splits(info, kind, 20, 1)
    for name, g in groupings.items():
        maes = []
        for tr, te in sp:
            p = np.zeros((len(te), E.shape[1])); gm = {}
            for k in set(g[tr]): gm[k] = E[tr][g[tr] == k].mean(0)
            glob = E[tr].mean(0)
            for j, i in enumerate(te): p[j] = gm.get(g[i], glob)
            maes.append(np.abs(p-E[te]).mean())
        print('%-5s %-40s MAE %.3f' % (kind, name, np.mean(maes)))
