import sys,json,numpy as np,collections
from ds import *
ds,model=sys.argv[1],sys.argv[2]
hdr,rows,info,arr,cols=load(ds)
m=json.load(open(model+'/model.json'))
som=np.load(model+'/som.npy'); uc=np.load(model+'/unit_category.npy')[0].astype(int)
P='BALAN_CANON' if m['multi_model']['variant']=='canonical' else 'BALAN'
X=arr[P]
d=((X[:,None,:]-som[None])**2).sum(-1); bmu=d.argmin(1); cat=uc[bmu]
tab=collections.defaultdict(collections.Counter)
for i in range(len(rows)):
    tab[cat[i]][(info['family'][i],int(info['phi'][i]))]+=1
for c in sorted(tab): print(c, dict(tab[c]))
print('sigmas',[c and round(c['sigma'],4) for c in m['multi_model']['categories']])
