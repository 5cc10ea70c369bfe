import numpy as np
def load_pcd(path):
    with open(path) as f:
        lines=f.read().splitlines()
    i=0
    fields=None
    while True:
        l=lines[i]; i+=1
        if l.startswith('FIELDS'): fields=l.split()[1:]
        if l.startswith('DATA'): break
    a=np.array([[float(v) for v in l.split()] for l in lines[i:] if l.strip()])
    return a[:,:3]
