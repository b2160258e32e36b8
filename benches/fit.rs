//! Benchmarks of the fit: one fit of 10 (Table 2) and 100 (synthetic) points, and a
//! 10 000-replicate bootstrap of Table 2 on a pool of 2 threads.
//!
//! For a paired comparison in the same run, the group `gauss_newton_ls` times the solver this
//! crate used before Levenberg–Marquardt (argmin's `GaussNewtonLS` with a backtracking Armijo line
//! search on dynamic nalgebra vectors), copied here; the library has one solver.
//!
//! The bench also writes its inputs under `target/fit_bench/` (Table 2, the 100 points, the
//! bootstrap's case-resample indices, and our replicates' answers) so that
//! `python3 benches/fit_scipy.py` times scipy's `least_squares(method="lm")` on the same problems
//! and checks it reaches the same minima.
//!
//! ```text
//! cargo bench --bench fit                 # all
//! cargo bench --bench fit -- table2       # a filter
//! python3 benches/fit_scipy.py            # after the bench: the scipy loop on the same resamples
//! ```

use std::fmt::Write as _;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::Rng as _;
use rayon::prelude::*;
use riedel::dataset::table2;
use riedel::fit::{BootstrapOptions, FitOptions, bootstrap, case_indices, fit_set, solve};
use riedel::law::ArctanLaw;

const REPLICATES: usize = 10_000;
const THREADS: usize = 2;
const SEED: u64 = 1;

/// The solver before this one, for comparison (all parameters free, no bounds, unit weights).
mod gauss_newton {
    use argmin::core::{Error, Executor, Jacobian, Operator, State};
    use argmin::solver::gaussnewton::GaussNewtonLS;
    use argmin::solver::linesearch::BacktrackingLineSearch;
    use argmin::solver::linesearch::condition::ArmijoCondition;
    use nalgebra::{DMatrix, DVector};
    use riedel::law::ArctanLaw;

    #[derive(Clone)]
    struct P<'a> {
        w: &'a [f64],
        y: &'a [f64],
    }

    fn law(q: &DVector<f64>) -> ArctanLaw {
        ArctanLaw::from_array([q[0], q[1], q[2], q[3]])
    }

    /// As the old `LawProblem`: a non-finite parameter is an error (without it the line search
    /// loops for ever on NaN costs).
    fn check(q: &DVector<f64>) -> Result<(), Error> {
        if q.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(argmin::core::ArgminError::InvalidParameter {
                text: "non-finite parameters".into(),
            }
            .into())
        }
    }

    impl Operator for P<'_> {
        type Param = DVector<f64>;
        type Output = DVector<f64>;
        fn apply(&self, q: &DVector<f64>) -> Result<DVector<f64>, Error> {
            check(q)?;
            let l = law(q);
            Ok(DVector::from_iterator(
                self.w.len(),
                self.w.iter().zip(self.y).map(|(w, y)| l.eval(*w) - y),
            ))
        }
    }

    impl Jacobian for P<'_> {
        type Param = DVector<f64>;
        type Jacobian = DMatrix<f64>;
        fn jacobian(&self, q: &DVector<f64>) -> Result<DMatrix<f64>, Error> {
            check(q)?;
            let l = law(q);
            let mut j = DMatrix::zeros(self.w.len(), 4);
            for (i, w) in self.w.iter().enumerate() {
                let g = l.jacobian(*w);
                for k in 0..4 {
                    j[(i, k)] = g[k];
                }
            }
            Ok(j)
        }
    }

    /// (parameters, RSS) or `None` when the solver failed.
    pub fn solve(w: &[f64], y: &[f64], start: ArctanLaw) -> Option<(ArctanLaw, f64)> {
        let ls = BacktrackingLineSearch::new(ArmijoCondition::new(1e-4).ok()?)
            .rho(0.5)
            .ok()?;
        let solver = GaussNewtonLS::new(ls).with_tolerance(1e-10).ok()?;
        let p = P { w, y };
        let q0 = DVector::from_column_slice(&start.to_array());
        let res = Executor::new(p.clone(), solver)
            .configure(|s| s.param(q0).max_iters(200))
            .ctrlc(false)
            .run()
            .ok()?;
        let q = res.state().get_best_param()?.clone();
        let r = p.apply(&q).ok()?;
        Some((law(&q), r.norm_squared()))
    }
}

fn write_inputs(
    dir: &Path,
    sets: &[(&str, &[f64], &[f64])],
    fit_rust: &[(ArctanLaw, Option<f64>, bool)],
) {
    std::fs::create_dir_all(dir).expect("target/fit_bench");
    for (name, w, y) in sets {
        let mut s = String::from("omega_rad,s_over_t\n");
        for (a, b) in w.iter().zip(*y) {
            writeln!(s, "{a:.17e},{b:.17e}").unwrap();
        }
        std::fs::write(dir.join(format!("{name}.csv")), s).unwrap();
    }
    let n = sets[0].1.len();
    let mut s = String::new();
    for k in 0..REPLICATES {
        let idx: Vec<String> = case_indices(SEED, k, n)
            .iter()
            .map(|i| i.to_string())
            .collect();
        writeln!(s, "{}", idx.join(",")).unwrap();
    }
    std::fs::write(dir.join("resamples_table2.csv"), s).unwrap();
    let mut s = String::from("replicate,a,b,c,d,rss,at_edge\n");
    for (k, (p, rss, edge)) in fit_rust.iter().enumerate() {
        writeln!(
            s,
            "{k},{:.17e},{:.17e},{:.17e},{:.17e},{},{edge}",
            p.a,
            p.b,
            p.c,
            p.d,
            rss.map(|v| format!("{v:.17e}")).unwrap_or_default()
        )
        .unwrap();
    }
    std::fs::write(dir.join("replicates_rust.csv"), s).unwrap();
}

fn benches(c: &mut Criterion) {
    let table2 = table2();
    let (w10, y10) = (table2.omegas(), table2.ratios());
    let opts = FitOptions::default();

    let truth = ArctanLaw {
        a: 1.0,
        b: 2.0,
        c: 0.8,
        d: 1.6,
    };
    let mut r = riedel::rng::stream(1, 0);
    let w100: Vec<f64> = (0..100)
        .map(|_| r.random_range(5f64..60.0).to_radians())
        .collect();
    let y100: Vec<f64> = w100
        .iter()
        .map(|w| truth.eval(*w) + 0.05 * (r.random::<f64>() - 0.5))
        .collect();

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(THREADS)
        .build()
        .expect("thread pool");
    let fit = fit_set(&table2, &opts).unwrap();
    let bo = BootstrapOptions {
        replicates: REPLICATES,
        seed: SEED,
        ..Default::default()
    };
    let boot = pool.install(|| bootstrap(&table2, &opts, &fit, &bo, &|| {}).unwrap());
    let answers: Vec<(ArctanLaw, Option<f64>, bool)> = boot
        .samples
        .iter()
        .map(|s| (s.params, s.rss, s.at_edge))
        .collect();
    let target = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fit_bench");
    write_inputs(
        &target,
        &[("table2", &w10, &y10), ("synthetic100", &w100, &y100)],
        &answers,
    );

    // The resamples of the bootstrap, materialised, for the solver-only loops.
    let resamples: Vec<(Vec<f64>, Vec<f64>)> = (0..REPLICATES)
        .map(|k| {
            let idx = case_indices(SEED, k, w10.len());
            (
                idx.iter().map(|&i| w10[i]).collect(),
                idx.iter().map(|&i| y10[i]).collect(),
            )
        })
        .collect();

    // Same minima? Both solvers on every resample, from the main fit.
    let (mut same, mut lm_lower, mut gn_lower, mut edge, mut gn_failed) = (0, 0, 0, 0, 0);
    let mut lm_not_converged = 0;
    for (w, y) in &resamples {
        let lm = solve(w, y, &[], &opts, fit.params).unwrap();
        lm_not_converged += usize::from(!lm.converged);
        let Some((gp, grss)) = gauss_newton::solve(w, y, fit.params) else {
            gn_failed += 1;
            continue;
        };
        if lm.ran_off || gp.b.abs() > 1e3 || gp.c.abs() > 1e3 {
            edge += 1;
        } else if (lm.rss - grss).abs() <= 1e-6 * grss {
            same += 1;
        } else if lm.rss < grss {
            lm_lower += 1;
        } else {
            gn_lower += 1;
        }
    }
    eprintln!(
        "minima on {REPLICATES} resamples, LM vs Gauss-Newton+LS: same to 1e-6 (relative RSS) {same}, \
         LM lower {lm_lower}, GN lower {gn_lower}, at the edge in either {edge}, GN failed {gn_failed}; \
         LM not converged in {} iterations {lm_not_converged}",
        opts.max_iters
    );

    let mut g = c.benchmark_group("fit");
    g.bench_function("lm_table2_10_points", |b| {
        b.iter(|| solve(&w10, &y10, &[], &opts, opts.start).unwrap())
    });
    g.bench_function("gauss_newton_ls_table2_10_points", |b| {
        b.iter(|| gauss_newton::solve(&w10, &y10, opts.start).unwrap())
    });
    g.bench_function("lm_synthetic_100_points", |b| {
        b.iter(|| solve(&w100, &y100, &[], &opts, opts.start).unwrap())
    });
    g.bench_function("gauss_newton_ls_synthetic_100_points", |b| {
        b.iter(|| gauss_newton::solve(&w100, &y100, opts.start).unwrap())
    });
    g.finish();

    let mut g = c.benchmark_group("bootstrap");
    g.sample_size(10);
    g.bench_function("bootstrap_table2_10000_replicates_2_threads", |b| {
        b.iter(|| pool.install(|| bootstrap(&table2, &opts, &fit, &bo, &|| {}).unwrap()))
    });
    g.bench_function("lm_loop_table2_10000_resamples_2_threads", |b| {
        b.iter(|| {
            pool.install(|| {
                resamples
                    .par_iter()
                    .map(|(w, y)| solve(w, y, &[], &opts, fit.params).map(|s| s.rss).ok())
                    .collect::<Vec<_>>()
            })
        })
    });
    g.bench_function(
        "gauss_newton_ls_loop_table2_10000_resamples_2_threads",
        |b| {
            b.iter(|| {
                pool.install(|| {
                    resamples
                        .par_iter()
                        .map(|(w, y)| gauss_newton::solve(w, y, fit.params).map(|s| s.1))
                        .collect::<Vec<_>>()
                })
            })
        },
    );
    g.finish();
}

criterion_group!(fit_benches, benches);
criterion_main!(fit_benches);
