#!/usr/bin/env python3
"""Write the shear-box configs of the bodies (issue 24): for each body of sims/bodies/bodies.toml
and each of its thicknesses, sims/bodies/<body>/<body>_T<km>km.toml — the standard box of
sims/table2/PSS_Tref.toml (T = 100 m, 10 diameters across T, W = 4 T, L = 1204.8 m, pure
strike-slip) made of the body's calibrated material (sims/materials/<calibration>/material.toml, the
material's `calibration` in bodies.toml, default its name;
with the [time] of its calibration) and standing for the body through [body] (its gravity then
set by the body's Π_t; src/sim/body.rs). The drive's offsets scale with the material's strain at
failure σ_t/E against the paper's Table 1 material at the same resolution (the reference box's
offsets 1.5, 0.5 and 0.05 % of T), so that the fractures form at comparable points of the drive.

Usage: python3 scripts/body_configs.py   (from the repository root; reads calibration.json)
"""
import json, os, sys, tomllib

ROOT = os.getcwd()
REF_SIGMA_T, REF_E = 3.43e6, 10.8e6 * 1e3  # Table 1 at 10 across: reports/dem_material/drift.csv
bodies = tomllib.load(open("sims/bodies/bodies.toml", "rb"))
mats = {m["name"]: m for m in bodies["material"]}
base = open("sims/table2/PSS_Tref.toml").read()
packing = base[base.index("[packing.shear_box]"):base.index("[time]")].strip()
for b in bodies["body"]:
    m = mats[b["material"]]
    calib = m.get("calibration", m["name"])
    mdir = os.path.join("sims/materials", calib)
    cal = json.load(open(os.path.join(mdir, "calibration.json")))
    if not cal["converged"]:
        print(f"{b['name']}: material {m['name']} is not calibrated within the tolerance", file=sys.stderr)
    mat_toml = open(os.path.join(mdir, "material.toml" if cal["converged"] else "material_not_converged.toml")).read()
    mat_table = mat_toml[mat_toml.index("[material]"):].strip()
    spec = tomllib.load(open(os.path.join("sims/materials", calib + ".toml"), "rb"))
    time = spec.get("time", {})
    q = cal["measured"]
    f = (q["tensile_strength_pa"] / q["youngs_modulus_pa"]) / (REF_SIGMA_T / REF_E)
    os.makedirs(os.path.join("sims/bodies", b["name"]), exist_ok=True)
    for t_km in b["thickness_km"]:
        name = f"{b['name']}_T{t_km:g}km"
        pi_t = m["density_kg_m3"] * b["gravity_m_s2"] * t_km * 1e3 / m["tensile_strength_pa"]
        text = f"""# {b['name'].capitalize()}: the standard shear box (sims/table2/PSS_Tref.toml: T = 100 m, 10
# diameters across T, W = 4 T, pure strike-slip) made of {m['name']} and standing for a brittle layer
# {t_km:g} km thick, Π_t = ρgT/σ_t = {pi_t:.4g} (the box's gravity is set from it: [body]).
# Written by scripts/body_configs.py from sims/bodies/bodies.toml and sims/materials/{calib}/.
# Offsets × {f:.4f} (the material's σ_t/E over Table 1's): the fractures form at comparable points.
# Run: riedel sweep sims/bodies/{b['name']}/*.toml --seeds 1-4 --out sims/out/bodies --reports reports/bodies/{b['name']}

{mat_table}

{packing}

[time]
dt_rule = "{time.get('dt_rule', 'p_wave')}"
dt_factor = {time.get('dt_factor', 0.5)}
damping = {time.get('damping', 0.4)}

[experiment]
kind = "shear_box"
mode = "pss"
theta_deg = 0.0
speed_m_s = 0.1
offset_m = {1.5 * f:.6f}
measure_at_offset_m = {0.5 * f:.6f}
notch_height_over_t = 0.25
base_thickness_radii = 2.0
wall_thickness_radii = 2.0
settle_steps = 1500
progress_every_m = {0.05 * f:.6f}

[measure]

[body]
name = "{b['name']}"
gravity_m_s2 = {b['gravity_m_s2']}
thickness_m = {t_km * 1e3:.1f}
material = "{m['name']}"
density_kg_m3 = {m['density_kg_m3']}
tensile_strength_pa = {m['tensile_strength_pa']:.6e}
ucs_pa = {m['ucs_pa']:.6e}
model_tensile_strength_pa = {q['tensile_strength_pa']:.6e}
model_ucs_pa = {q['ucs_pa']:.6e}
model_youngs_modulus_pa = {q['youngs_modulus_pa']:.6e}
"""
        open(os.path.join("sims/bodies", b["name"], name + ".toml"), "w").write(text)
        print(f"sims/bodies/{b['name']}/{name}.toml: Π_t {pi_t:.4g}, offsets × {f:.4f}")
