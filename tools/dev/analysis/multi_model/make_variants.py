# Build modified datasets from a saved dataset: python3 make_variants.py SRC OUTROOT
import sys, numpy as np
from ds import *
src,root=sys.argv[1],sys.argv[2]
hdr,rows,info,arr,cols=load(src)
H={h:j for j,h in enumerate(hdr)}
ori=cols['BALAN']; can=cols['BALAN_CANON']
def copyrows(): return [list(r) for r in rows]
# swapped features
r=copyrows()
for x in r:
    for a,b in zip(ori,can): x[b]=x[a]
save(root+'/ori_in_canon',hdr,r,src)      # canonical variant reads oriented features -> SOM(oriented), GRNN(theta,phi,delta)
r=copyrows()
for x in r:
    for a,b in zip(ori,can): x[a]=x[b]
save(root+'/canon_in_ori',hdr,r,src)      # oriented variant reads canonical features -> SOM(canonical), GRNN(theta)
# grasp columns made constant (GRNN ignores a constant input); tool-pose key then merges, trial numbers keep rows distinct
def const(cols_to_zero, name, base_rows=None):
    r=[list(x) for x in (base_rows or rows)]
    cnt={}
    for x in r:
        for c in cols_to_zero: x[H[c]]='0'
        k=(x[0],x[H['phi']],x[H['delta']]); x[H['trial']]=str(cnt.get(k,0)); cnt[k]=cnt.get(k,0)+1
    save(root+'/'+name,hdr,r,src); return r
const(['delta'],'no_delta')
const(['phi'],'no_phi')
rr=[list(x) for x in rows]
for x in rr:
    for a,b in zip(ori,can): x[b]=x[a]
const(['delta'],'ori_in_canon_no_delta',rr)
const(['phi'],'ori_in_canon_no_phi',rr)
