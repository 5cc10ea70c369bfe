import csv, numpy as np, json, os, sys
def load(d):
    with open(os.path.join(d,'trials.csv')) as f:
        r=csv.reader(f); hdr=next(r); rows=list(r)
    info={'tool':[x[0] for x in rows],'family':[x[1] for x in rows],
          'phi':np.array([float(x[2]) for x in rows]),'delta':np.array([float(x[3]) for x in rows]),
          'trial':np.array([int(x[4]) for x in rows])}
    cols={}
    for j,h in enumerate(hdr):
        if '_' in h and h.rsplit('_',1)[1].isdigit():
            p=h.rsplit('_',1)[0]; cols.setdefault(p,[]).append(j)
    arr={p:np.array([[float(x[j]) for j in js] for x in rows]) for p,js in cols.items()}
    return hdr,rows,info,arr,cols
def save(d,hdr,rows,src=None):
    os.makedirs(d,exist_ok=True)
    with open(os.path.join(d,'trials.csv'),'w',newline='') as f:
        w=csv.writer(f); w.writerow(hdr); w.writerows(rows)
    if src and os.path.exists(os.path.join(src,'dataset.json')):
        import shutil; shutil.copy(os.path.join(src,'dataset.json'),d)
