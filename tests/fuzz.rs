//! Issue 12: every reader answers arbitrary bytes and arbitrary mutations of the shipped files
//! with `Ok` or an error naming the file — never a panic, never a hang. (Checkpoints, binary,
//! are fed arbitrary bytes with and without their header; a damaged real one is refused in
//! tests/resume.rs.)
//!
//! A short budget runs in `cargo test` (32 cases per reader and input kind); a long one with
//! `PROPTEST_CASES=10000 cargo test --test fuzz`.

use proptest::prelude::*;

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(32)
}

fn shipped(rel: &str) -> Vec<u8> {
    std::fs::read(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).unwrap()
}

/// A mutation of a file: cut at a point, overwrite a byte, delete a range, or insert bytes.
#[derive(Debug, Clone)]
enum Mutation {
    Cut(usize),
    Set(usize, u8),
    Delete(usize, usize),
    Insert(usize, Vec<u8>),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let byte = prop_oneof![
        Just(b','),
        Just(b'\n'),
        Just(b'"'),
        Just(b'#'),
        Just(b'-'),
        Just(b'e'),
        Just(b'N'),
        any::<u8>()
    ];
    let ins = prop_oneof![
        Just(b"NaN".to_vec()),
        Just(b"inf".to_vec()),
        Just(b"1e300".to_vec()),
        Just(b"1e-300".to_vec()),
        Just(b",".to_vec()),
        Just(b"\n".to_vec()),
        Just(b"-0".to_vec()),
        prop::collection::vec(any::<u8>(), 0..8)
    ];
    prop_oneof![
        any::<usize>().prop_map(Mutation::Cut),
        (any::<usize>(), byte).prop_map(|(i, b)| Mutation::Set(i, b)),
        (any::<usize>(), 0usize..64).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (any::<usize>(), ins).prop_map(|(i, b)| Mutation::Insert(i, b)),
    ]
}

fn apply(mut v: Vec<u8>, ms: &[Mutation]) -> Vec<u8> {
    for m in ms {
        let n = v.len().max(1);
        match m {
            Mutation::Cut(i) => v.truncate(i % n),
            Mutation::Set(i, b) if !v.is_empty() => v[i % n] = *b,
            Mutation::Delete(i, k) if !v.is_empty() => {
                let s = i % n;
                let e = (s + k).min(v.len());
                v.drain(s..e);
            }
            Mutation::Insert(i, b) => {
                let s = i % (v.len() + 1);
                v.splice(s..s, b.iter().copied());
            }
            _ => {}
        }
    }
    v
}

/// Every reader, on `bytes`: Ok, or an error whose message names `origin`.
fn all_readers(bytes: &[u8]) -> Result<(), TestCaseError> {
    let text = String::from_utf8_lossy(bytes);
    let named = |e: String| -> Result<(), TestCaseError> {
        prop_assert!(e.contains("f.x"), "error without the file name: {e}");
        Ok(())
    };
    if let Err(e) = riedel::dataset::parse_csv(bytes, "f.x") {
        named(e.to_string())?;
    }
    if let Err(e) = riedel::inversion::catalogue::Catalogue::parse(&text, "f.x") {
        named(e.to_string())?;
    }
    if let Err(e) = riedel::dem::packing::parse_csv(&text, "f.x") {
        named(e.to_string())?;
    }
    if let Err(e) = riedel::dem::packing::parse_groups_csv(&text, "f.x", 4) {
        named(e.to_string())?;
    }
    if let Err(e) = riedel::sim::cracks_file::parse_csv(bytes, "f.x") {
        named(format!("{e:#}"))?;
    }
    if let Err(e) = riedel::dem::yade::parse_yade_cracks(&text, "f.x") {
        named(e.to_string())?;
    }
    if let Err(e) = riedel::dataset::DigitizerSidecar::from_toml(&text, "f.x") {
        named(e.to_string())?;
    }
    // the TOML config and the fit JSON carry no file name of their own: Ok or Err, no panic
    let _ = riedel::sim::SimConfig::from_toml_str(&text);
    let _ = serde_json::from_slice::<riedel::fit::FitResult>(bytes);
    // a checkpoint is binary: Ok or Err, no panic, with and without its header
    use riedel::sim::checkpoint::decode;
    let _ = decode(bytes, "x");
    let _ = decode(&[b"RIEDELCK".as_slice(), bytes].concat(), "x");
    // with the current header and a digest that matches, so the payload reaches the decoder
    use sha2::Digest as _;
    let digest = sha2::Sha256::digest(bytes);
    let _ = decode(&[b"RIEDELC2".as_slice(), &digest, bytes].concat(), "x");
    Ok(())
}

const SHIPPED: &[&str] = &[
    "datasets/dem_donze2021_table2.csv",
    "datasets/dem_generated.csv",
    "datasets/catalogue.csv",
    "datasets/independent_estimates.csv",
    "sims/uniaxial_compression.toml",
    "fits/default.json",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        all_readers(&bytes)?;
    }

    #[test]
    fn mutated_shipped_files_never_panic(
        k in 0..SHIPPED.len(),
        ms in prop::collection::vec(mutation(), 1..4),
    ) {
        let base = shipped(SHIPPED[k]);
        all_readers(&apply(base, &ms))?;
    }

    #[test]
    fn mutated_packing_and_cracks_never_panic(ms in prop::collection::vec(mutation(), 1..4)) {
        // the head of a shipped packing, and a crack table, keep each case fast
        let pk: Vec<u8> = shipped("sims/packings/uniax_packing.csv").into_iter().take(2000).collect();
        all_readers(&apply(pk, &ms))?;
        let cracks = b"step,time_s,x_m,y_m,z_m,kind,size_m,nx,ny,nz,energy_j,i,j\n\
            10,1e-6,0.1,0.2,0.3,tensile,0.002,1,0,0,1e-9,0,1\n\
            12,2e-6,0.1,0.25,0.3,shear,0.002,0,1,0,2e-9,1,2\n".to_vec();
        all_readers(&apply(cracks, &ms))?;
        let yade = b"# iter time p0 p1 p2 type size norm0 norm1 norm2 nrg onJnt\n\
            100 0.001 0.1 0.2 0.3 1 0.002 1 0 0 1e-9 0\n".to_vec();
        all_readers(&apply(yade, &ms))?;
    }
}

/// Issue 12: DBSCAN on one crack at y = 1e300 (and other extremes) panicked.
#[test]
fn dbscan_far_points_do_not_panic() {
    use riedel::dem::measure::dbscan::{dbscan, dbscan_brute_force};
    for pts in [
        vec![[0.0, 1e300]],
        vec![[0.0, 0.0], [0.0, 1e300], [0.1, 0.0]],
        vec![[-1e308, 0.0], [1e308, 0.0], [0.0, 0.0]],
    ] {
        assert_eq!(dbscan(&pts, 0.5, 1), dbscan_brute_force(&pts, 0.5, 1));
    }
}

/// A GeoJSON position: 0–4 numbers, ordinary, huge, tiny, negative zero, or not finite as JSON
/// spells them (issue 27: `[12]` panicked).
fn position() -> impl Strategy<Value = String> {
    let num = prop_oneof![
        (-1e3f64..1e3).prop_map(|v| format!("{v}")),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("1e-320".to_string()),
        Just("-0".to_string()),
        Just("null".to_string()),
        Just("\"1\"".to_string()),
    ];
    prop::collection::vec(num, 0..5).prop_map(|v| format!("[{}]", v.join(",")))
}

/// The header of the shipped catalogue, with columns dropped, repeated, swapped or misspelt.
fn catalogue_header() -> impl Strategy<Value = (Vec<usize>, Option<(usize, String)>)> {
    let n = shipped_catalogue_header().len();
    (
        prop::collection::vec(0..n, 0..n + 2),
        prop::option::of((0..n, "[a-z_]{0,12}")),
    )
}

fn shipped_catalogue_header() -> Vec<String> {
    let text = String::from_utf8(shipped("datasets/catalogue.csv")).unwrap();
    text.lines()
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    /// Any position in a LineString or MultiLineString: Ok, or an error naming the file.
    #[test]
    fn geojson_positions_never_panic(ps in prop::collection::vec(position(), 0..5), multi in any::<bool>()) {
        let coords = format!("[{}]", ps.join(","));
        let geometry = if multi {
            format!(r#"{{"type":"MultiLineString","coordinates":[{coords},[[0,0],[1,1]]]}}"#)
        } else {
            format!(r#"{{"type":"LineString","coordinates":{coords}}}"#)
        };
        let text = format!(
            r#"{{"type":"FeatureCollection","features":[{{"type":"Feature","properties":{{"name":"a"}},"geometry":{geometry}}}]}}"#
        );
        if let Err(e) = riedel::traces::read::read_geojson(&text, "f.geojson", None) {
            prop_assert!(e.to_string().contains("f.geojson"), "{e}");
        }
    }

    /// The shipped catalogue's rows under any arrangement of its header: Ok, or an error that
    /// names the file.
    #[test]
    fn catalogue_headers_never_panic((cols, typo) in catalogue_header()) {
        let names = shipped_catalogue_header();
        let mut header: Vec<String> = cols.iter().map(|&i| names[i].clone()).collect();
        if let Some((i, t)) = typo {
            if i < header.len() {
                header[i] = t;
            }
        }
        let text = String::from_utf8(shipped("datasets/catalogue.csv")).unwrap();
        let body: String = text.lines().skip(1).map(|l| format!("{l}\n")).collect();
        let csv = format!("{}\n{body}", header.join(","));
        if let Err(e) = riedel::inversion::catalogue::Catalogue::parse(&csv, "f.csv") {
            prop_assert!(e.to_string().contains("f.csv"), "{e}");
        }
    }
}
