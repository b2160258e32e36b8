#!/usr/bin/env python3
"""Issue 23 item 2: riedel's measurement (both methods, default options) against the hand labels
of tests/fixtures/labelled/ (made without the measurement), at every labelled offset and for the
labels' `longer` rules (and, where a field has one, the `longer` set of its second labeller,
rule `second_labeller_longer`). Tolerances of the issue: count within ±1, ω within 3°, S within 15 %.
Usage: RIEDEL=target/release/riedel [METHODS=spectral,dbscan,segments] [EXTRA='key = value;...'] python3 scripts/measure_vs_labels.py reports/measure_vs_labels.csv
(measure outputs go to /tmp/lab/)."""
import json,subprocess,csv,sys,os
R=os.environ.get('RIEDEL','riedel')
rows=[]
fields={
 'yade_T60_d8':dict(yade='tests/fixtures/yade/cracks_shear_box.txt',top=60,T=60,box='-75,75,-300,300',sumf='tests/fixtures/yade/summary.json',offs=[0.2,0.3,0.4]),
 'yade_T100_d10_seed11':dict(yade='tests/fixtures/yade_d10/cracks_shear_box.txt',top=100,T=100,box='-200,200,-400,400',sumf='tests/fixtures/yade_d10/summary.json',offs=[0.3,0.5]),
 'yade_T100_d10_seed12':dict(yade='tests/fixtures/yade_d10_seed12/cracks_shear_box.txt',top=100,T=100,box='-200,200,-400,400',sumf='tests/fixtures/yade_d10_seed12/summary.json',offs=[0.3,0.5]),
 # held out: made and labelled after every constant of the measurement was chosen (2026-12-23)
 'yade_T100_d10_seed13':dict(yade='tests/fixtures/yade_d10_seed13/cracks_shear_box.txt',top=100,T=100,box='-200,200,-400,400',sumf='tests/fixtures/yade_d10_seed13/summary.json',offs=[0.3,0.5]),
 # held out from the segments change of 2026-12-23 (flanks at w): made and labelled after it
 'yade_T100_d10_seed14':dict(yade='tests/fixtures/yade_d10_seed14/cracks_shear_box.txt',top=100,T=100,box='-200,200,-400,400',sumf='tests/fixtures/yade_d10_seed14/summary.json',offs=[0.3,0.5]),
 # held out from the segments method as shipped: made and labelled blind after its last change (two variants were then tried on it: docs/dem.md)
 'yade_T100_d10_seed15':dict(yade='tests/fixtures/yade_d10_seed15/cracks_shear_box.txt',top=100,T=100,box='-200,200,-400,400',sumf='tests/fixtures/yade_d10_seed15/summary.json',offs=[0.3,0.5]),
 # the held-out test of 2026-12-23 (tests/fixtures/labelled/README.md): labelled twice, blind, then measured once
 'yade_T100_d10_seed16':dict(yade='tests/fixtures/yade_d10_seed16/cracks_shear_box.txt',top=100,T=100,box='-200,200,-400,400',sumf='tests/fixtures/yade_d10_seed16/summary.json',offs=[0.3,0.5]),
 'riedel_PSS_Tref_d7_seed1':dict(run='tests/fixtures/labelled/riedel_PSS_Tref_d7_seed1',offs=[0.5,1.0]),
 'riedel_TT_20_d7_seed1':dict(run='tests/fixtures/labelled/riedel_TT_20_d7_seed1',offs=[0.5,1.0]),
}
out_csv=sys.argv[1]
os.makedirs('/tmp/lab',exist_ok=True)
methods=os.environ.get('METHODS','spectral,dbscan,segments').split(',')
extra=[e.strip() for e in os.environ.get('EXTRA','').split(';') if e.strip()]
for method in methods:
 for name,f in fields.items():
     lab={ (float(r['offset_m']),r['rule']):r for r in csv.DictReader(open(f'tests/fixtures/labelled/{name}/label_summary.csv'))}
     # a second, blind labelling of the field (scripts/label_stability.py compares the two)
     second=f'tests/fixtures/labelled/{name}/second_labeller/label_summary.csv'
     if os.path.exists(second):
         for r in csv.DictReader(open(second)):
             if r['rule']=='longer': lab[(float(r['offset_m']),'second_labeller_longer')]=r
     for off in f['offs']:
         out=f'/tmp/lab/{name}_{off}_{method}'
         opt=f'/tmp/lab/opt_{method}.toml'
         open(opt,'w').write(f'[measure]\nmethod = "{method}"\n'+''.join(e+'\n' for e in extra))
         if 'yade' in f:
             s=json.load(open(f['sumf']))
             cmd=[R,'measure','--yade',f['yade'],'--top-z-m',str(f['top']),'--thickness-m',str(f['T']),f'--box-m={f["box"]}','--drive-start-iter',str(s['drive_start_iter']),'--speed-m-s',str(s['speed_m_s']),'--at-offset-m',str(off),'--out',out,'--options',opt]
         else:
             cmd=[R,'measure',f['run'],'--at-offset-m',str(off),'--out',out,'--options',opt]
         p=subprocess.run(cmd,capture_output=True,text=True)
         if p.returncode: print(name,off,'ERR',p.stderr[-300:]); continue
         m=json.load(open(out+'/measure.json'))['measurement']
         n=m['n_longer'] if method=='dbscan' else m['n_fractures']
         om=m['omega_mean_deg']; S=m['spacing_mean_m']
         res=[]
         for rule in ('longer','chained_longer(D09+D11)','longer_confidence_high_medium','second_labeller_longer'):
             if (off,rule) not in lab: continue
             L=lab[(off,rule)]
             ln,lo,ls=int(L['n_fractures']),float(L['omega_deg_mean']),float(L['spacing_m_mean'])
             ok=(abs(n-ln)<=1, om is not None and abs(om-lo)<=3, S is not None and abs(S/ls-1)<=0.15)
             res.append(f"{rule[:12]}: n {ln} ω {lo:.1f} S {ls:.0f} {'PASS' if all(ok) else 'fail'+str([int(x) for x in ok])}")
             rows.append(dict(field=name,offset_m=off,method=method,rule=rule,label_n=ln,label_omega_deg=lo,label_spacing_m=ls,n=n,omega_deg=None if om is None else round(om,2),spacing_m=None if S is None else round(S,1),count_ok=ok[0],omega_ok=ok[1],spacing_ok=ok[2],passes=all(ok)))
         print(f"{name:28s} {off:4} got n {n} ω {om if om is None else round(om,1)} S {S if S is None else round(S)} | "+' | '.join(res))

with open(out_csv,'w',newline='') as fh:
    w=csv.DictWriter(fh,fieldnames=list(rows[0].keys())); w.writeheader(); w.writerows(rows)
print(sum(r['passes'] for r in rows),'of',len(rows),'comparisons pass')
