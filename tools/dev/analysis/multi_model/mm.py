# A numpy re-implementation of affordflow's multi-model (thesis 6.3) for experiments that need
# options the CLI does not expose (k_max, GRNN input scaling, grasp inputs for any features).
# Follows nodes/learning/{som,kmeans,som_kmeans,grnn,architectures,evaluation}.cpp; its own RNG.
import numpy as np
from ds import load

def hex_pos(rows, cols):
    p = np.zeros((rows*cols, 2))
    for r in range(rows):
        for c in range(cols):
            p[r*cols+c] = (c + (0.5 if r % 2 else 0.0), r*np.sqrt(3)/2)
    return p

def train_som(X, rows, cols, epochs=100):
    m = rows*cols; pos = hex_pos(rows, cols)
    mean = X.mean(0); C = np.cov(X - mean, rowvar=False)
    ev, evec = np.linalg.eigh(C); idx = np.argsort(ev)[::-1][:2]
    comps = evec[:, idx]*np.sqrt(np.maximum(ev[idx], 0))
    long_axis = 0 if cols >= rows else 1; axes = [long_axis, 1-long_axis]
    coords = np.zeros((m, 2))
    for a in range(2):
        p = pos[:, axes[a]]; lo, hi = p.min(), p.max()
        coords[:, a] = 2*(p-lo)/(hi-lo)-1 if hi > lo else 0
    W = mean + coords @ comps.T
    L2 = ((pos[:, None]-pos[None])**2).sum(-1)
    r0 = max(1.0, max(rows, cols)/4.0); r1 = 1.0
    for e in range(epochs):
        t = e/(epochs-1) if epochs > 1 else 1.0
        rad = r0 + (r1-r0)*t
        b = bmus(W, X)
        H = np.exp(-L2/(2*rad*rad))
        S = np.zeros_like(W); cnt = np.zeros(m)
        np.add.at(S, b, X); np.add.at(cnt, b, 1)
        den = H @ cnt; num = H @ S
        ok = den > 1e-30
        W[ok] = num[ok]/den[ok, None]
    return W

def bmus(W, X):
    d = (X**2).sum(1)[:, None] - 2*X@W.T + (W**2).sum(1)[None]
    return d.argmin(1)

def kmeans(X, k, rng, restarts=10, iters=300):
    best = None
    n = len(X)
    for _ in range(restarts):
        C = np.zeros((k, X.shape[1])); C[0] = X[rng.integers(n)]
        near = ((X-C[0])**2).sum(1)
        for c in range(1, k):
            tot = near.sum()
            if tot > 0:
                pr = near/tot; pick = rng.choice(n, p=pr)
            else:
                pick = rng.integers(n)
            C[c] = X[pick]; near = np.minimum(near, ((X-C[c])**2).sum(1))
        lab = None
        for it in range(iters):
            D = ((X[:, None]-C[None])**2).sum(-1); nl = D.argmin(1)
            if lab is not None and (nl == lab).all(): break
            lab = nl
            bestd = D.min(1).copy()
            for c in range(k):
                mm = lab == c
                if mm.any(): C[c] = X[mm].mean(0)
                else:
                    f = bestd.argmax(); C[c] = X[f]; bestd[f] = 0
        D = ((X[:, None]-C[None])**2).sum(-1); lab = D.argmin(1); inertia = D.min(1).sum()
        if best is None or inertia < best[0]: best = (inertia, lab.copy(), C.copy())
    return best[1], best[2]

def davies_bouldin(X, lab, C):
    k = len(C); used = [c for c in range(k) if (lab == c).any()]
    if len(used) < 2: return np.inf
    s = {c: np.linalg.norm(X[lab == c]-C[c], axis=1).mean() for c in used}
    tot = 0
    for i in used:
        w = 0
        for j in used:
            if i == j: continue
            sep = np.linalg.norm(C[i]-C[j])
            if sep <= 0: return np.inf
            w = max(w, (s[i]+s[j])/sep)
        tot += w
    return tot/len(used)

def balance(lab, k):
    h = np.bincount(lab, minlength=k).astype(float)
    h /= h.max(); return h.std(ddof=1)

def som_kmeans(W, sample_bmu, kmin, kmax, rng, weight=2.0):
    kmax = min(kmax, len(W)-1); best = None
    for k in range(max(2, kmin), kmax+1):
        lab, C = kmeans(W, k, rng)
        q = davies_bouldin(W, lab, C) + weight*balance(lab[sample_bmu], k)
        if best is None or q < best[0]: best = (q, lab, k)
    return best

def grnn_predict(Xtr, Ytr, Xq, sigma):
    d = ((Xq[:, None]-Xtr[None])**2).sum(-1)
    d -= d.min(1, keepdims=True)
    w = np.exp(-d/(2*sigma*sigma))
    return (w@Ytr)/w.sum(1)

def fit_sigma(X, Y, rng, folds=5, points=10, tol=1e-3, maxit=10):
    n = len(X); s = np.sqrt(((X-X.mean(0))**2).sum(1).mean())
    if not s > 0: s = 1.0
    lo, hi = s/50, max(2*s, 2*s/50)
    order = rng.permutation(n); fold = np.zeros(n, int); fold[order] = np.arange(n) % min(folds, n)
    cache = []
    for f in range(min(folds, n)):
        te = fold == f; tr = ~te
        if not tr.any(): tr = te
        d = ((X[te][:, None]-X[tr][None])**2).sum(-1); d -= d.min(1, keepdims=True)
        cache.append((d, Y[tr], Y[te]))
    def err(sg):
        tot = 0; cnt = 0
        for d, ytr, yte in cache:
            w = np.exp(-d/(2*sg*sg)); p = (w@ytr)/w.sum(1); tot += np.abs(p-yte).sum(); cnt += p.size
        return tot/cnt
    memo = {}; best = (np.inf, None); a, b = lo, hi
    for it in range(maxit):
        step = (b-a)/(points-1); prev = best[0]
        for i in range(points):
            x = b if i == points-1 else a+step*i
            if x not in memo: memo[x] = err(x)
            if memo[x] < best[0]: best = (memo[x], x)
        if it > 0 and not (prev-best[0] >= tol*max(abs(prev), 1e-300)): break
        a = max(lo, best[1]-step); b = min(hi, best[1]+step)
        if not b > a: break
    return best[1]

class MultiModel:
    """inputs: 'theta' or 'grasp' (theta, phi, delta) or 'phi' (theta, phi);
    scale: 'std' (affordflow) or 'raw' (degrees / cm as they are)."""
    def __init__(self, X, E, phi, delta, theta, inputs, kmax, shape, rng, scale='std', kmin=2):
        self.theta = np.asarray(theta, float); self.inputs = inputs; self.scale = scale
        self.W = train_som(X, *shape)
        b = bmus(self.W, X)
        q, ulab, k = som_kmeans(self.W, b, kmin, kmax, rng)
        self.unit_cat = ulab; self.k = k
        self.sample_cat = ulab[b]
        cols = [np.tile(self.theta, 1)]
        self.sc = [self.theta.std(ddof=1)]
        if inputs in ('grasp', 'phi'): self.sc.append(phi.std(ddof=1) if phi.std() > 1e-12 else 1)
        if inputs == 'grasp': self.sc.append(delta.std(ddof=1) if delta.std() > 1e-12 else 1)
        if scale == 'raw': self.sc = [1.0]*len(self.sc)
        self.E, self.phi, self.delta = E, phi, delta
        self.fallback = E.mean(0)
        self.fit(self.sample_cat, rng)
    def rows_in(self, phi, delta):
        K = len(self.theta)
        cols = [self.theta/self.sc[0]]
        if self.inputs in ('grasp', 'phi'): cols.append(np.full(K, phi/self.sc[1]))
        if self.inputs == 'grasp': cols.append(np.full(K, delta/self.sc[2]))
        return np.stack(cols, 1)
    def fit(self, cat, rng):
        self.models = {}
        for c in range(self.k):
            ix = np.where(cat == c)[0]
            if len(ix) == 0: continue
            Xi = np.concatenate([self.rows_in(self.phi[i], self.delta[i]) for i in ix])
            Yi = self.E[ix].reshape(-1)
            self.models[c] = (Xi, Yi, fit_sigma(Xi, Yi, rng))
    def shuffled(self, rng):
        import copy
        m = copy.copy(self); m.fit(rng.permutation(self.sample_cat), rng); return m
    def predict(self, X, phi, delta):
        c = self.unit_cat[bmus(self.W, X)]
        out = np.zeros((len(X), len(self.theta)))
        for i in range(len(X)):
            if c[i] not in self.models: out[i] = self.fallback; continue
            Xi, Yi, s = self.models[c[i]]
            out[i] = grnn_predict(Xi, Yi, self.rows_in(phi[i], delta[i]), s)
        return out

def splits(info, kind, runs, seed, folds=4):
    tool = np.array(info['tool']); n = len(tool)
    if kind == '1OUT':
        return [(np.where(tool != t)[0], np.where(tool == t)[0]) for t in sorted(set(tool))]
    rng = np.random.default_rng(seed+1000)
    keys = [(info['tool'][i], info['phi'][i], info['delta'][i]) for i in range(n)]
    groups = {}
    for i, k in enumerate(keys): groups.setdefault(k, []).append(i)
    glist = list(groups.values()); out = []
    for s in range(runs):
        if s % folds == 0:
            fold = np.zeros(n, int); ctr = 0
            for gi in rng.permutation(len(glist)):
                for i in rng.permutation(glist[gi]): fold[i] = ctr % folds; ctr += 1
        te = fold == s % folds
        out.append((np.where(~te)[0], np.where(te)[0]))
    return out

def evaluate(X, E, info, inputs, kmax=12, shape=(8, 10), runs=20, seed=1, scale='std', kinds=('RAND', '1OUT'), theta=None, kmin=2):
    phi, delta = info['phi'], info['delta']
    theta = theta if theta is not None else np.arange(E.shape[1])*360.0/E.shape[1]
    res = {}
    for kind in kinds:
        mae = []; bl = []; ks = []
        for r, (tr, te) in enumerate(splits(info, kind, runs, seed)):
            rng = np.random.default_rng([seed, r, hash(kind) % 1000])
            m = MultiModel(X[tr], E[tr], phi[tr], delta[tr], theta, inputs, kmax, shape, rng, scale, kmin)
            p = m.predict(X[te], phi[te], delta[te]); pb = m.shuffled(rng).predict(X[te], phi[te], delta[te])
            mae.append(np.abs(p-E[te]).mean()*100); bl.append(np.abs(pb-E[te]).mean()*100); ks.append(m.k)
        M, B = np.mean(mae), np.mean(bl)
        res[kind] = dict(mae=M, bl=B, pi=100*(B-M)/B, k=np.mean(ks))
    return res

def fmt(res):
    return ' | '.join('%s MAE %.3f BL %.3f PI %5.1f%% K %.1f' % (k, v['mae'], v['bl'], v['pi'], v['k']) for k, v in res.items())
