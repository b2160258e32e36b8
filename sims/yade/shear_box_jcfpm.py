# Yade (2023.02a, JCFpm) run of riedel's shear-box protocol on a packing written by `riedel pack`,
# to make a crack file *written by Yade itself* for `riedel measure --yade` (issue 12, item 6).
# The protocol follows riedel::dem::experiment::shear_box (Table 1 material, γ_int = 1.3, dt =
# 0.5·min R/√(E/ρ), damping 0.4, gravity −10 m/s² along z): the base (2 mean radii) and the
# side and end walls (2 mean radii) are driven, each with the half (x < 0 or x > 0) it lies in;
# the bonds crossing x = 0 with their contact point below 0.25·T are cut (the notch); 200 steps
# settle, then the halves move at ±v along y (pure strike-slip, v = 0.1 m/s) up to the offset.
#
# Run from the repository root:
#   riedel pack sims/yade/yade_box.toml --out tests/fixtures/yade/packing.csv
#   OFFSET=0.2 yade -n -x sims/yade/shear_box_jcfpm.py
# Writes sims/out/yade_shear_box/{cracks_shear_box.txt, summary.json}. The committed fixture
# tests/fixtures/yade/ is that output (see its README).
import json, math, os, time
from yade import O
from yade.wrapper import *
from yade import utils

root = os.getcwd()
packing = os.environ.get('PACKING', os.path.join(root, 'tests', 'fixtures', 'yade', 'packing.csv'))
offset = float(os.environ.get('OFFSET', '0.2'))
out = os.path.join(root, 'sims', 'out', 'yade_shear_box')
os.makedirs(out, exist_ok=True)
E, rho, ksr, phi, t, c, gamma = 15e9, 2500.0, 0.3, 18.0, 4.5e6, 45e6, 1.3
v, settle, notch = 0.1, 200, 0.25
O.materials.append(JCFpmMat(type=1, young=E, poisson=ksr, frictionAngle=math.radians(phi),
                            residualFrictionAngle=math.radians(phi), density=rho,
                            tensileStrength=t, cohesion=c, label='mat'))
rows = [l.strip().split(',') for l in open(packing) if l.strip() and not l.startswith('#')][1:]
for x, y, z, r in rows:
    O.bodies.append(utils.sphere((float(x), float(y), float(z)), float(r), material='mat'))
P = [b.state.pos for b in O.bodies]
R = [b.shape.radius for b in O.bodies]
rmean = sum(R) / len(R)
cmin = [min(p[a] for p in P) for a in range(3)]
cmax = [max(p[a] for p in P) for a in range(3)]
lower_z = min(p[2] - r for p, r in zip(P, R))
upper_z = max(p[2] + r for p, r in zip(P, R))
T = upper_z - lower_z
neg, pos = [], []
for b in O.bodies:
    p = b.state.pos
    base = p[2] < cmin[2] + 2 * rmean
    wall = (p[0] < cmin[0] + 2 * rmean or p[0] > cmax[0] - 2 * rmean or
            p[1] < cmin[1] + 2 * rmean or p[1] > cmax[1] - 2 * rmean)
    if base or wall:
        b.state.blockedDOFs = 'xyzXYZ'
        b.state.vel = (0, 0, 0)
        (neg if p[0] < 0 else pos).append(b.id)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=gamma, label='aabb')]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=gamma, label='geom')],
                    [Ip2_JCFpmMat_JCFpmMat_JCFpmPhys(cohesiveTresholdIteration=1)],
                    [Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM(recordCracks=True, Key='shear_box', label='law')]),
    NewtonIntegrator(damping=0.4, gravity=(0, 0, -10)),
]
O.dt = 0.5 * min(R) / math.sqrt(E / rho)
os.chdir(out)  # the crack file cracks_<Key>.txt goes to the working directory
if os.path.exists('cracks_shear_box.txt'):
    os.remove('cracks_shear_box.txt')
O.step()
aabb.aabbEnlargeFactor = 1.0
geom.interactionDetectionFactor = 1.0
n_bonds = sum(1 for i in O.interactions if i.isReal)
# The notch: bonds across x = 0 whose contact point lies below 0.25·T.
cut = 0
notch_top = lower_z + notch * T
for i in O.interactions:
    if not i.isReal:
        continue
    a, b = O.bodies[i.id1].state.pos, O.bodies[i.id2].state.pos
    if (a[0] < 0) != (b[0] < 0) and i.geom.contactPoint[2] < notch_top:
        O.interactions.erase(i.id1, i.id2)
        cut += 1
t0 = time.time()
O.run(settle - 1, True)
drive_start_iter, drive_start_s = O.iter, O.time
for k in neg:
    O.bodies[k].state.vel = (0, v, 0)
for k in pos:
    O.bodies[k].state.vel = (0, -v, 0)
steps = int(math.ceil(offset / (2 * v * O.dt)))
O.run(steps, True)
wall = time.time() - t0
json.dump(dict(particles=len(O.bodies), bonds=n_bonds, notch_bonds_cut=cut, steps=O.iter,
               dt_s=O.dt, drive_start_iter=drive_start_iter, drive_start_s=drive_start_s,
               speed_m_s=v, offset_m=2 * v * (O.time - drive_start_s), top_z_m=upper_z,
               thickness_m=T, lower_m=[min(p[0] - r for p, r in zip(P, R)), min(p[1] - r for p, r in zip(P, R)), lower_z],
               upper_m=[max(p[0] + r for p, r in zip(P, R)), max(p[1] + r for p, r in zip(P, R)), upper_z],
               wall_s=wall, yade='2023.02a'),
          open('summary.json', 'w'), indent=2)
print(open('summary.json').read())
