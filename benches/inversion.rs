//! Band mode over the whole paper catalogue: 10⁶ Monte-Carlo samples in total
//! (⌈10⁶ / 13⌉ per system), with the published law and with a 200-replicate bootstrap ensemble.
//!
//! ```text
//! cargo bench --bench inversion
//! ```

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use riedel::inversion::{BandOptions, Catalogue, LawSource, invert_catalogue};
use riedel::law::ArctanLaw;

const TOTAL: usize = 1_000_000;

fn bench_band(c: &mut Criterion) {
    let cat = Catalogue::paper();
    let per_system = TOTAL.div_ceil(cat.systems.len());
    let opts = BandOptions::new(per_system, 1).unwrap();
    let p = ArctanLaw::PUBLISHED;
    // A seeded, deterministic ensemble around the published constants.
    let ensemble: Vec<ArctanLaw> = (0..200)
        .map(|i| {
            let t = (i as f64 * 0.618_033_988_75).fract() - 0.5;
            ArctanLaw {
                a: p.a * (1.0 + 0.1 * t),
                b: p.b * (1.0 - 0.05 * t),
                ..p
            }
        })
        .collect();
    let fit = LawSource::Fit {
        label: "bench".into(),
        point: p,
        ensemble,
        omega_range_deg: None,
        at_edge: false,
        converged: true,
    };

    let mut g = c.benchmark_group("band_mode_catalogue");
    g.throughput(Throughput::Elements(
        (per_system * cat.systems.len()) as u64,
    ));
    g.sample_size(20);
    g.bench_function("published_law_1e6_samples", |b| {
        b.iter(|| invert_catalogue(&cat, &LawSource::Published, &opts).unwrap())
    });
    g.bench_function("bootstrap_ensemble_1e6_samples", |b| {
        b.iter(|| invert_catalogue(&cat, &fit, &opts).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench_band);
criterion_main!(benches);
