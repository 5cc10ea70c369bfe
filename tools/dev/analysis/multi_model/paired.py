import json,sys,numpy as np
# paired per-run MAE difference oriented - canonical (same splits: labels must match)
for pair in sys.argv[1:]:
    a,b=pair.split(':'); ra=json.load(open(a)); rb=json.load(open(b)); out=[]
    for s in ('RAND','1OUT'):
        pa=ra['splits'][s]['BALAN']['per_run']; pb=rb['splits'][s]['BALAN']['per_run']
        assert [x['label'] for x in pa]==[x['label'] for x in pb]
        d=np.array([x['mae_cm'] for x in pa])-np.array([x['mae_cm'] for x in pb])
        out.append('%s ori-can MAE %+.3f +- %.3f (se), ori better in %d/%d runs'%(s,d.mean(),d.std(ddof=1)/np.sqrt(len(d)),(d<0).sum(),len(d)))
    print(a.split('/')[-1],'vs',b.split('/')[-1],': ',' | '.join(out))
