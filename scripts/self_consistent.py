#!/usr/bin/env python3
"""Issue 24 item 5: the self-consistent thickness of a body's catalogued systems from the body's
own DEM points (datasets/dem_bodies.csv): the T at which the DEM box standing for the body at T
(its Π_t) gives the observed spacing, S_obs = T · (S/T)_DEM(T), with (S/T)_DEM interpolated
linearly in T between the body's thicknesses, and its ±1 realization-sd envelope. Only inside
the DEM's thickness range (no extrapolation). ω is reported beside it: the DEM's ω at that T
against the observed range (pure strike-slip boxes only; a mismatch says the system is not in
the DEM's mode, or the law's ω does not carry to the body).
Usage: python3 scripts/self_consistent.py BODY OUT.csv"""
import csv, re, sys

body, out = sys.argv[1], sys.argv[2]
pts = []
for r in csv.DictReader(open('datasets/dem_bodies.csv')):
    if r['body'] != body or not (r['s_over_t'] or r['spacing']):
        continue
    st = float(r['s_over_t']) if r['s_over_t'] else float(r['spacing']) / float(r['thickness'])
    t_km = float(re.search(r'_T([0-9.]+)km', r['id']).group(1))
    reals = int(re.search(r'(\d+) realizations', r['note']).group(1))
    pts.append(dict(t=t_km * 1e3, st=st, sd=float(r['s_over_t_sd'] or 0),
                    w=float(r['omega_deg']), wsd=float(r['omega_sd_deg'] or 0), n=reals))
pts.sort(key=lambda p: p['t'])
if len(pts) < 2:
    sys.exit(f'{body}: fewer than 2 DEM thicknesses with a longer set in datasets/dem_bodies.csv')

def interp(t, key):
    for a, b in zip(pts, pts[1:]):
        if a['t'] <= t <= b['t']:
            f = (t - a['t']) / (b['t'] - a['t'])
            return a[key] + f * (b[key] - a[key])
    return None

grid = [pts[0]['t'] + k * (pts[-1]['t'] - pts[0]['t']) / 2000 for k in range(2001)]
rows = []
for c in csv.DictReader(open('datasets/catalogue.csv')):
    if c['body'] != body:
        continue
    s_lo, s_hi = float(c['spacing_lo_m']), float(c['spacing_hi_m'])
    w_lo, w_hi = float(c['omega_lo_deg']), float(c['omega_hi_deg'])
    def hits(k):  # T where T·(S/T + k·sd) lies in the observed spacing range
        return [t for t in grid if s_lo <= t * (interp(t, 'st') + k * interp(t, 'sd')) <= s_hi]
    mid, lo_env, hi_env = hits(0), hits(-1), hits(1)
    env = mid + lo_env + hi_env
    w_dem = [interp(t, 'w') for t in mid] or [interp(t, 'w') for t in env]
    rows.append(dict(
        id=c['id'], body=body, spacing_lo_m=s_lo, spacing_hi_m=s_hi, omega_lo_deg=w_lo, omega_hi_deg=w_hi,
        dem_t_range_m=f"{pts[0]['t']:.0f}-{pts[-1]['t']:.0f}",
        realizations=min(p['n'] for p in pts),
        t_lo_m=round(min(mid)) if mid else '', t_hi_m=round(max(mid)) if mid else '',
        t_lo_1sd_m=round(min(env)) if env else '', t_hi_1sd_m=round(max(env)) if env else '',
        dem_omega_lo_deg=round(min(w_dem), 1) if w_dem else '', dem_omega_hi_deg=round(max(w_dem), 1) if w_dem else '',
        omega_agrees=(bool(w_dem) and min(w_dem) <= w_hi and max(w_dem) >= w_lo),
        note=('no T in the DEM range gives the observed S' if not env else
              'S only inside the ±1 sd envelope' if not mid else 'S reproduced')
             + ''.join(f'; {w} end at the DEM range edge (the interval may extend beyond it)'
                       for w, v in (('lower', min(env) if env else None), ('upper', max(env) if env else None))
                       if v is not None and v in (grid[0], grid[-1])),
    ))
with open(out + '.tmp', 'w', newline='') as fh:
    w = csv.DictWriter(fh, fieldnames=list(rows[0].keys())); w.writeheader(); w.writerows(rows)
import os; os.replace(out + '.tmp', out)
for r in rows: print(r)
