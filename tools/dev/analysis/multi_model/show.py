import json,sys
for f in sys.argv[1:]:
    r=json.load(open(f)); s=[]
    for sp in ('RAND','1OUT'):
        m=list(r['splits'][sp].values())[0]
        s.append('%s MAE %.3f BL %.3f PI %5.1f%% K %.1f'%(sp,m['mae_cm'],m['mae_bl_cm'],m['pi_pct'],m.get('categories',float('nan'))))
    print('%-45s'%f.split('/')[-1], ' | '.join(s))
