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
       python3 scripts/body_configs.py --mode transtension --theta 30 --out sims/bodies_probe/transtension \
           --only earth_T10km,mars_T90km
   (the same boxes driven in transtension or transpression at divergence/convergence angle θ [°];
   the names get a _TT30 / _TP30 suffix; --only keeps the listed <body>_T<km>km boxes)
"""
import argparse, json, os, sys, tomllib

ap = argparse.ArgumentParser()
ap.add_argument("--mode", default="pss", choices=["pss", "transtension", "transpression"])
ap.add_argument("--theta", type=float, default=0.0, help="divergence/convergence angle [deg]")
ap.add_argument("--out", default="sims/bodies", help="directory of the configs (<out>/<body>/)")
ap.add_argument("--only", default="", help="comma-separated <body>_T<km>km names to write")
args = ap.parse_args()
if args.mode == "pss" and args.theta != 0.0:
    sys.exit(f"--theta {args.theta}: pure strike-slip has θ = 0")
if args.mode != "pss" and not 0.0 < args.theta < 90.0:
    sys.exit(f"--theta {args.theta}: {args.mode} needs 0 < θ < 90 degrees")
only = [n for n in args.only.split(",") if n]
probe = args.out != "sims/bodies"
suffix = "" if args.mode == "pss" else f"_{'TT' if args.mode == 'transtension' else 'TP'}{args.theta:g}"
drive = "pure strike-slip" if args.mode == "pss" else f"{args.mode}, θ = {args.theta:g}°"

ROOT = os.getcwd()
REF_SIGMA_T, REF_E = 3.43e6, 10.8e6 * 1e3  # Table 1 at 10 across: reports/dem_material/drift.csv
bodies = tomllib.load(open("sims/bodies/bodies.toml", "rb"))
mats = {m["name"]: m for m in bodies["material"]}
base = open("sims/table2/PSS_Tref.toml").read()
packing = base[base.index("[packing.shear_box]"):base.index("[time]")].strip()
boxes = [f"{b['name']}_T{t:g}km" for b in bodies["body"] for t in b["thickness_km"]]
unknown = [n for n in only if n not in boxes]
if unknown:
    sys.exit(f"--only: no box named {', '.join(unknown)} in sims/bodies/bodies.toml "
             f"(the boxes: {', '.join(boxes)})")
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
    for t_km in b["thickness_km"]:
        box = f"{b['name']}_T{t_km:g}km"
        if only and box not in only:
            continue
        name = box + suffix
        run_line = (f"riedel sweep {args.out}/{b['name']}/*.toml --seeds 1-4 --out sims/out/bodies_probe "
                    f"--reports reports/bodies_probe/{os.path.basename(args.out.rstrip('/'))}" if probe else
                    f"riedel sweep sims/bodies/{b['name']}/*.toml --seeds 1-4 --out sims/out/bodies --reports reports/bodies/{b['name']}")
        os.makedirs(os.path.join(args.out, b["name"]), exist_ok=True)
        pi_t = m["density_kg_m3"] * b["gravity_m_s2"] * t_km * 1e3 / m["tensile_strength_pa"]
        text = f"""# {b['name'].capitalize()}: the standard shear box (sims/table2/PSS_Tref.toml: T = 100 m, 10
# diameters across T, W = 4 T, {drive}) made of {m['name']} and standing for a brittle layer
# {t_km:g} km thick, Π_t = ρgT/σ_t = {pi_t:.4g} (the box's gravity is set from it: [body]).
# Written by scripts/body_configs.py from sims/bodies/bodies.toml and sims/materials/{calib}/.
# Offsets × {f:.4f} (the material's σ_t/E over Table 1's): the fractures form at comparable points.
# Run: {run_line}

{mat_table}

{packing}

[time]
dt_rule = "{time.get('dt_rule', 'p_wave')}"
dt_factor = {time.get('dt_factor', 0.5)}
damping = {time.get('damping', 0.4)}

[experiment]
kind = "shear_box"
mode = "{args.mode}"
theta_deg = {args.theta:.1f}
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
        path = os.path.join(args.out, b["name"], name + ".toml")
        open(path, "w").write(text)
        print(f"{path}: Π_t {pi_t:.4g}, offsets × {f:.4f}, {drive}")

