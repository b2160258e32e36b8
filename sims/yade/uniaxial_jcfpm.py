# Yade (2023.02a, JCFpm) reference run of the uniaxial protocol on sims/packings/uniax_packing.csv,
# for comparison with `riedel sim sims/uniaxial_{compression,tension}.toml`.
# Run from the repository root: LOADING=compression yade -n -x sims/yade/uniaxial_jcfpm.py
# (or LOADING=tension).
# Writes sims/out/yade_<loading>/{summary.json, stress_strain.csv, cracks_<loading>.txt}.
# Optional environment (defaults: Table 1 and the reference prism): GAMMA (interaction range),
# DT_FACTOR (dt = DT_FACTOR·min(r)/√(E/ρ), default 0.5), PACKING (a packing CSV x,y,z,r from the repository root), OUT (the output folder).
import json, math, os, time
from yade import O
from yade.wrapper import *
from yade import utils

loading = os.environ.get('LOADING', 'compression')
root = os.getcwd()
out = os.environ.get('OUT', os.path.join(root, 'sims', 'out', 'yade_' + loading))
os.makedirs(out, exist_ok=True)
E, rho, ksr, phi, t, c = 15e9, 2500.0, 0.3, 18.0, 4.5e6, 45e6
gamma = float(os.environ.get('GAMMA', '1.3'))
packing = os.environ.get('PACKING', os.path.join('sims', 'packings', 'uniax_packing.csv'))
rate = 0.5
O.materials.append(JCFpmMat(type=1, young=E, poisson=ksr, frictionAngle=math.radians(phi),
                            residualFrictionAngle=math.radians(phi), density=rho,
                            tensileStrength=t, cohesion=c, label='mat'))
rows = [l.strip().split(',') for l in open(os.path.join(root, packing))][1:]
for x, y, z, r in rows:
    O.bodies.append(utils.sphere((float(x), float(y), float(z)), float(r), material='mat'))
zs = [b.state.pos[2] for b in O.bodies]
rs = [b.shape.radius for b in O.bodies]
rmean = sum(rs) / len(rs)
L0 = max(z + r for z, r in zip(zs, rs)) - min(z - r for z, r in zip(zs, rs))
xs = [b.state.pos[0] for b in O.bodies]; ys = [b.state.pos[1] for b in O.bodies]
A = (max(x + r for x, r in zip(xs, rs)) - min(x - r for x, r in zip(xs, rs))) * \
    (max(y + r for y, r in zip(ys, rs)) - min(y - r for y, r in zip(ys, rs)))
v = rate * L0 / 2
sign = 1.0 if loading == 'compression' else -1.0
bottom, top = [], []
for b in O.bodies:
    if b.state.pos[2] < min(zs) + 2 * rmean:
        bottom.append(b.id); b.state.blockedDOFs = 'z'; b.state.vel = (0, 0, sign * v)
    elif b.state.pos[2] > max(zs) - 2 * rmean:
        top.append(b.id); b.state.blockedDOFs = 'z'; b.state.vel = (0, 0, -sign * v)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=gamma, label='aabb')]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=gamma, label='geom')],
                    [Ip2_JCFpmMat_JCFpmMat_JCFpmPhys(cohesiveTresholdIteration=1)],
                    [Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM(recordCracks=True, Key=loading, label='law')]),
    NewtonIntegrator(damping=0.4),
]
O.dt = float(os.environ.get('DT_FACTOR', '0.5')) * min(rs) / math.sqrt(E / rho)
os.chdir(out)  # the crack file cracks_<Key>.txt goes to the working directory
O.step()
aabb.aabbEnlargeFactor = 1.0
geom.interactionDetectionFactor = 1.0
n_bonds = sum(1 for i in O.interactions if i.isReal and i.phys.isCohesive)
samples, peak, peak_s = [], 0.0, None
t0 = time.time()
while True:
    O.run(10, True)
    ft = sum(O.forces.f(i)[2] for i in top); fb = sum(O.forces.f(i)[2] for i in bottom)
    s = (ft - fb) / (2 * A); eps = 2 * v * O.time / L0
    row = (O.iter, O.time, eps, s, law.nbTensCracks, law.nbShearCracks)
    samples.append(row)
    if abs(s) > peak:
        peak, peak_s = abs(s), row
    if (row[4] + row[5]) > 0 and row is not peak_s and abs(s) < 0.5 * peak:
        break
    if O.iter > 400000:
        break
wall = time.time() - t0
fit = [(r[2], abs(r[3])) for r in samples if r[0] <= peak_s[0] and 0.1 * peak <= abs(r[3]) <= 0.5 * peak]
mx = sum(p[0] for p in fit) / len(fit); my = sum(p[1] for p in fit) / len(fit)
Ey = sum((p[0] - mx) * (p[1] - my) for p in fit) / sum((p[0] - mx) ** 2 for p in fit)
with open(os.path.join(out, 'stress_strain.csv'), 'w') as f:
    f.write('step,time_s,strain,stress_pa,cracks_tensile,cracks_shear\n')
    for r in samples:
        f.write(','.join(str(x) for x in r) + '\n')
json.dump(dict(interaction_range=gamma, particles=len(O.bodies), bonds=n_bonds, steps=O.iter, wall_s=wall,
               ns_per_bond_step=wall * 1e9 / (O.iter * n_bonds), young_modulus_pa=Ey,
               peak_stress_pa=peak, strain_at_peak=peak_s[2], cracks_tensile=peak_s[4],
               cracks_shear=peak_s[5], n_bottom=len(bottom), n_top=len(top), dt_s=O.dt),
          open(os.path.join(out, 'summary.json'), 'w'), indent=2)
print(open(os.path.join(out, 'summary.json')).read())
