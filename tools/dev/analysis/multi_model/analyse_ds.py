import sys
from ds import *
d=sys.argv[1]
hdr,rows,info,arr,cols=load(d)
tool=np.array(info['tool']); phi=info['phi']; delta=info['delta']; fam=np.array(info['family'])
E=arr['eff']*100
def agg(keys):
    # mean effect vector per group; return fitted values
    out=np.zeros_like(E); ks=list(zip(*keys))
    g={}
    for i,k in enumerate(ks): g.setdefault(k,[]).append(i)
    for k,ix in g.items(): out[ix]=E[ix].mean(0)
    return out,len(g)
print('dataset',d,'rows',len(rows),'trials/tool-pose',len(rows)/len(set(zip(tool,phi,delta))))
print('MAE (cm) of predicting every trial by the mean effect vector of its group (in-sample):')
for name,keys in [('all',[np.zeros(len(tool))]),('family',[fam]),('phi',[phi]),('family+phi',[fam,phi]),
                  ('family+phi+delta',[fam,phi,delta]),('tool',[tool]),('tool+phi',[tool,phi]),('tool+delta',[tool,delta]),('tool+phi+delta',[tool,phi,delta])]:
    f,n=agg(keys); print('  %-18s groups %4d  MAE %.3f'%(name,n,np.abs(E-f).mean()))
# delta effect size
f,_=agg([tool,phi]); print('mean |effect - mean over delta of (tool,phi)| = %.3f cm'%np.abs(E-f).mean())
for P in ['BALAN','BALAN_CANON']:
    X=arr[P]
    print(P)
    # per (tool,phi) : max distance between delta variants
    dd=[];dp=[];dt=[]
    tps={}
    for i in range(len(tool)): tps.setdefault((tool[i],phi[i],delta[i]),[]).append(i)
    mean={k:X[v].mean(0) for k,v in tps.items()}
    tools=sorted(set(tool))
    for t in tools:
        for p in (-90,0,90):
            for a,b in ((-2,0),(0,2),(-2,2)):
                dd.append(np.linalg.norm(mean[(t,p,a)]-mean[(t,p,b)]))
        for dl in (-2,0,2):
            for a,b in ((-90,0),(0,90),(-90,90)):
                dp.append(np.linalg.norm(mean[(t,a,dl)]-mean[(t,b,dl)]))
    for i,t in enumerate(tools):
        for u in tools[i+1:]:
            dt.append(np.linalg.norm(mean[(t,0,0)]-mean[(u,0,0)]))
    print('  distance between tool-poses differing only in delta: mean %.4f max %.4f  (zero: %d of %d)'%(np.mean(dd),np.max(dd),np.sum(np.array(dd)<1e-9),len(dd)))
    print('  ... only in phi:   mean %.4f min %.4f'%(np.mean(dp),np.min(dp)))
    print('  ... different tools (phi 0, delta 0): mean %.4f min %.4f'%(np.mean(dt),np.min(dt)))
    print('  distinct feature vectors: %d'%len(np.unique(np.round(X,9),axis=0)))
