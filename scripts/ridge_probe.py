#!/usr/bin/env python3
"""Exploratory probe (issue 23, 2026-12-23), not a measurement: the dominant orientation of the
ridges of the smoothed crack density on the labelled Yade fields, against the labels' `longer` ω.

For each field and offset: the labels' selection (scripts/label_render.py `select`), a 2-D
histogram on `cell` m cells, the Hessian of its Gaussian smoothing (σ = `sigma_m` m); a ridge
pixel has λ₁ < 0 and |λ₁| > `ratio`·|λ₂|; its strike ω = atan2(dx, dy) of the ridge direction;
printed: the (−λ₁)-weighted median and the 5°-histogram mode of ω over ridge pixels with ω in
(10°, 85°). Seed 16 (held out) is deliberately not in the list.

Usage: /usr/bin/python3 scripts/ridge_probe.py [cell_m sigma_m ratio]   (default 2 5 2)
Measured (docs: the stop-34 note): at 2 m, σ 5 m, ratio 2 the median is within 3° of the labels'
longer ω on 5 of 10 offsets (errors 8.2, 1.6, 4.3, 3.2, 2.0, 0.4, 6.4, 8.7, 2.7, 2.0° for seeds
11-15 at 0.3/0.5 m), closer than `segments` on the held-out seeds 14-15, but it pulls every field
towards ~40° and moves with σ (σ 7 m: 2-9° lower). A lead for a ridge-tracing measurement, not one.
"""
import os, sys, json, csv, numpy as np

import importlib.util
spec=importlib.util.spec_from_file_location('lr',os.path.join(os.path.dirname(os.path.abspath(__file__)),'label_render.py')); lr=importlib.util.module_from_spec(spec); spec.loader.exec_module(lr)
from scipy import ndimage
F={'seed11':('yade_d10','yade_T100_d10_seed11'),'seed12':('yade_d10_seed12','yade_T100_d10_seed12'),'seed13':('yade_d10_seed13','yade_T100_d10_seed13'),'seed14':('yade_d10_seed14','yade_T100_d10_seed14'),'seed15':('yade_d10_seed15','yade_T100_d10_seed15')}
cell=float(sys.argv[1]) if len(sys.argv)>1 else 2.0
sig_m=float(sys.argv[2]) if len(sys.argv)>2 else 5.0
ratio=float(sys.argv[3]) if len(sys.argv)>3 else 2.0
for k,(fx,lab) in F.items():
    class A: pass
    a=A(); a.format='yade'; a.cracks=f'tests/fixtures/{fx}/cracks_shear_box.txt'; a.summary=f'tests/fixtures/{fx}/summary.json'
    a.drive_start_s=None; a.speed_m_s=None; a.progress=None; a.thickness_m=None; a.top_z_m=None; a.box_m=None
    try:
        c,geo=lr.load(a)
    except Exception as e:
        print('load fail',e); raise
    labs={(float(r['offset_m']),r['rule']):r for r in csv.DictReader(open(f'tests/fixtures/labelled/{lab}/label_summary.csv'))}
    for off in [0.3,0.5]:
        m,_=lr.select(c,geo,off)
        x=c['x'][m]; y=c['y'][m]
        xe=np.arange(-150,150+cell,cell); ye=np.arange(-300,300+cell,cell)
        H,_,_=np.histogram2d(x,y,bins=[xe,ye])
        s=sig_m/cell
        Hxx=ndimage.gaussian_filter(H,s,order=(2,0)); Hyy=ndimage.gaussian_filter(H,s,order=(0,2)); Hxy=ndimage.gaussian_filter(H,s,order=(1,1))
        tr=Hxx+Hyy; det=Hxx*Hyy-Hxy**2; disc=np.sqrt(np.maximum(tr*tr/4-det,0))
        l1=tr/2-disc; l2=tr/2+disc   # l1 most negative
        ridge=(l1<0)&(np.abs(l1)>ratio*np.abs(l2))
        # eigenvector of l1: (Hxy, l1-Hxx) in (x,y)
        vx=Hxy; vy=l1-Hxx
        # ridge direction is perpendicular: (-vy, vx)
        dx=-vy; dy=vx
        w=np.degrees(np.arctan2(dx,dy)); w=(w+90)%180-90   # atan2(dx,dy) mod 180 in [-90,90)
        sel=ridge&(w>10)&(w<85)
        wt=(-l1)[sel]; wv=w[sel]
        o=np.argsort(wv); cw=np.cumsum(wt[o]); med=wv[o][np.searchsorted(cw,cw[-1]/2)]
        hist,edges=np.histogram(wv,bins=np.arange(10,86,5),weights=wt)
        mode=edges[np.argmax(hist)]+2.5
        L=labs[(off,'longer')]
        print(f"{k} {off} ridge ω median {med:5.1f} mode {mode:4.1f} | labels longer ω {float(L['omega_deg_mean']):5.1f} n {L['n_fractures']}")
