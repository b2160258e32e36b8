//! Benchmarks of the fit: one fit of 10 (Table 2) and 100 (synthetic) points, and a
//! 10 000-replicate bootstrap of Table 2 on the rayon pool (all cores).

use criterion::{Criterion, criterion_group, criterion_main};
use rand::Rng as _;
use riedel::dataset::parse_csv;
use riedel::fit::{BootstrapOptions, FitOptions, fit_set, solve};
use riedel::law::ArctanLaw;

fn benches(c: &mut Criterion) {
    let table2 = parse_csv(
        include_bytes!("../datasets/dem_donze2021_table2.csv"),
        "table2",
    )
    .unwrap();
    let (w10, y10) = (table2.omegas(), table2.ratios());
    let opts = FitOptions::default();
    c.bench_function("fit_table2_10_points", |b| {
        b.iter(|| solve(&w10, &y10, &[], &opts, opts.start).unwrap())
    });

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
    c.bench_function("fit_synthetic_100_points", |b| {
        b.iter(|| solve(&w100, &y100, &[], &opts, opts.start).unwrap())
    });

    let fit = fit_set(&table2, &opts).unwrap();
    let bo = BootstrapOptions {
        replicates: 10_000,
        seed: 1,
        ..Default::default()
    };
    let mut g = c.benchmark_group("bootstrap");
    g.sample_size(10);
    g.bench_function("bootstrap_table2_10000_replicates", |b| {
        b.iter(|| riedel::fit::bootstrap(&table2, &opts, &fit, &bo, &|| {}).unwrap())
    });
    g.finish();
}

criterion_group!(fit_benches, benches);
criterion_main!(fit_benches);
