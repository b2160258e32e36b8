//! Packing-generator bench: wall and CPU time of `riedel::dem::packing::generate` on shear boxes
//! in the proportions of `sims/table2/PSS_Tref.toml` (W = 4 T × L × T, L = 1204.8 m, T = 100 m,
//! porosity 0.42, radii ±30 %), with the mean radius chosen for about 10⁵ and 4·10⁵ spheres, at 1
//! and 2 threads. Each line gives the generator's report (porosity, overlaps, contacts).
//!
//! Run: `cargo bench --bench pack` (both sizes, 1 and 2 threads: ~5 min on an idle 2-core
//! machine). `PACK_N=100000,400000` picks the sizes, `PACK_THREADS=1,2` the thread counts,
//! `PACK_SEED` the seed (default 1). It prints the machine's load average before and after,
//! since a busy machine slows every figure. `PACK_V1=1` runs the first generator
//! (`riedel::dem::packing_v1`, the reference) instead.

use std::time::Instant;

use riedel::dem::packing::{GenerateSpec, generate};
use riedel::dem::packing_v1;

/// User + system CPU time of this process [s] (Linux `/proc/self/stat`, 10 ms ticks).
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let Some(p) = stat.rfind(')') else {
        return f64::NAN;
    };
    let f: Vec<f64> = stat[p + 2..]
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|x| x.parse().ok())
        .collect();
    if f.len() == 2 {
        (f[0] + f[1]) / 100.0
    } else {
        f64::NAN
    }
}

/// The aggregate `cpu` line of `/proc/stat`: (total, idle + iowait, steal) [ticks].
fn proc_stat() -> Option<(f64, f64, f64)> {
    let text = std::fs::read_to_string("/proc/stat").ok()?;
    let v: Vec<f64> = text
        .lines()
        .next()?
        .split_whitespace()
        .skip(1)
        .take(8)
        .filter_map(|x| x.parse().ok())
        .collect();
    (v.len() == 8).then(|| (v.iter().sum(), v[3] + v[4], v[7]))
}

/// How busy the machine was between two `/proc/stat` samples, beside this process's `cpu`
/// seconds: "machine 97 % busy (this bench 50 %, others 47 %), steal 3 %".
fn busy(a: Option<(f64, f64, f64)>, b: Option<(f64, f64, f64)>, cpu: f64) -> String {
    let (Some(a), Some(b)) = (a, b) else {
        return "machine load unknown".into();
    };
    let total = b.0 - a.0;
    if total <= 0.0 {
        return "machine load unknown".into();
    }
    let busy = 1.0 - (b.1 - a.1) / total;
    // 100 ticks per second per core
    let ours = cpu * 100.0 / total;
    format!(
        "machine {:.0} % busy (this bench {:.0} %, others {:.0} %), steal {:.0} %",
        100.0 * busy,
        100.0 * ours,
        100.0 * (busy - ours).max(0.0),
        100.0 * (b.2 - a.2) / total
    )
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// The PSS_Tref box (W = 4 T, T = 100 m) with the mean radius that gives about `n` spheres at
/// porosity 0.42 and radii uniform in R̄·(1 ± 0.3).
fn spec(n: usize, seed: u64) -> GenerateSpec {
    let (w, l, t) = (0.219_12 * 1204.8, 1204.8, 100.0);
    let porosity = 0.42;
    // E[u³] for u uniform in [0.7, 1.3]
    let eu3 = (1.3f64.powi(4) - 0.7f64.powi(4)) / (4.0 * 0.6);
    let r =
        ((1.0 - porosity) * w * l * t / (n as f64 * 4.0 / 3.0 * std::f64::consts::PI * eu3)).cbrt();
    GenerateSpec {
        box_m: [w, l, t],
        mean_radius_m: r,
        radius_spread: 0.3,
        porosity,
        seed,
    }
}

fn list(name: &str, default: &str) -> Vec<usize> {
    std::env::var(name)
        .unwrap_or_else(|_| default.into())
        .split(',')
        .map(|s| {
            s.trim()
                .parse()
                .expect("a comma-separated list of integers")
        })
        .collect()
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` passes nothing: then do a tiny run.
    let bench = std::env::args().any(|a| a == "--bench");
    let sizes = if bench {
        list("PACK_N", "100000,400000")
    } else {
        vec![3000]
    };
    let threads = list("PACK_THREADS", "1,2");
    let seed = std::env::var("PACK_SEED")
        .ok()
        .map(|s| s.parse().expect("PACK_SEED: an integer"))
        .unwrap_or(1);
    // PACK_V1=1: the first generator (the reference), for comparison
    let v1 = std::env::var("PACK_V1").is_ok_and(|v| v == "1");
    println!(
        "generator {}; load average before: {}",
        if v1 { "v1 (reference)" } else { "v2" },
        load()
    );
    for &n in &sizes {
        for &th in &threads {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(th)
                .build()
                .unwrap();
            let s = spec(n, seed);
            let (t0, c0, st0) = (Instant::now(), cpu_s(), proc_stat());
            let (_, rep) = pool
                .install(|| {
                    if v1 {
                        packing_v1::generate(&s)
                    } else {
                        generate(&s)
                    }
                })
                .unwrap();
            let (wall, cpu, st1) = (t0.elapsed().as_secs_f64(), cpu_s() - c0, proc_stat());
            println!(
                "n≈{n} ({} spheres, R̄ = {:.3} m), {th} thread(s): {wall:.1} s wall, {cpu:.1} s CPU; \
                 porosity {:.4}, max overlap {:.4} R, mean overlap {:.5} R, contacts/sphere {:.2}, bonds/sphere (γ 1.3) {:.2}; {} sweeps, {} neighbour builds; {}",
                rep.n_spheres,
                s.mean_radius_m,
                rep.porosity,
                rep.max_overlap_rel,
                rep.mean_overlap_rel,
                rep.contacts_per_sphere,
                rep.bonds_per_sphere,
                rep.sweeps,
                rep.neighbour_builds,
                busy(st0, st1, cpu)
            );
        }
    }
    println!("load average after: {}", load());
}
