//! Checkpoints of shear-box runs: `checkpoint.bin` in the run's folder, written atomically
//! every `--checkpoint-every-s` seconds (and `--checkpoint-every-steps` steps), and on Ctrl-C
//! (SIGINT) or SIGTERM, after which the run exits with status 130 (143 for SIGTERM). `riedel sim CONFIG --out DIR --resume`
//! (and `riedel sweep`, always) continues from it; the run then ends with the same files, byte
//! for byte, as one never interrupted (summary.json's wall and CPU times aside). A checkpoint
//! of another config, seed, generator or riedel version is refused.
//!
//! Format: the 8 bytes `RIEDELC2`, the 32-byte SHA-256 of the payload, then the payload: the
//! [`Checkpoint`] in postcard (serde, little-endian varints; f64 as their 8 bytes, so nothing is
//! rounded). The digest is checked before anything is decoded: a checkpoint whose bytes changed
//! (a bad disk, a copy cut short, a flipped bit) is refused as [`Corrupt`] (exit 1, the file
//! kept for inspection), never resumed from.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

use crate::dem::experiment::shear_box::{LoopState, Progress};
use crate::dem::{CrackEvent, SimState};

/// The checkpoint's file name in the run folder.
pub const FILE: &str = "checkpoint.bin";
const MAGIC: &[u8; 8] = b"RIEDELC2";
/// The header of the first layout (no digest).
const MAGIC_V1: &[u8; 8] = b"RIEDELCK";
/// Version of the checkpoint layout.
pub const FORMAT: u32 = 3;

/// A checkpoint whose bytes do not match their digest, or do not decode: refused, and kept.
#[derive(Debug, thiserror::Error)]
#[error(
    "corrupt checkpoint: {0}; it is kept for inspection: delete it to start the run again from step 0"
)]
pub struct Corrupt(pub String);
/// Default interval between checkpoints [s].
pub const DEFAULT_EVERY_S: f64 = 300.0;

/// Everything a shear-box run needs to continue.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// [`FORMAT`].
    pub format: u32,
    /// riedel's version that wrote it.
    pub riedel_version: String,
    /// The run's hash (config text, generator version, seed: `summary.json`'s `config_sha256`).
    pub run_sha256: String,
    /// The simulation's changing state.
    pub sim: SimState,
    /// The loop's state.
    pub state: LoopState,
    /// Crack events so far.
    pub cracks: Vec<CrackEvent>,
    /// Progress rows so far.
    pub progress: Vec<Progress>,
    /// Stepping wall time before this checkpoint [s].
    pub wall_s: f64,
}

/// When to write checkpoints, and whether to continue from one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Policy {
    /// Wall-clock interval [s]; 0 = none on time.
    pub every_s: f64,
    /// Step interval; `None` = none on steps.
    pub every_steps: Option<u64>,
    /// What to do with a checkpoint found in the run folder.
    pub resume: Resume,
}

/// What to do with a checkpoint found in the run folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resume {
    /// Start from step 0 (the checkpoint is replaced by this run's).
    No,
    /// Continue from it when it belongs to this run; start afresh otherwise (`sweep`).
    IfPresent,
    /// Continue from it; an error when there is none or it belongs to another run (`sim --resume`).
    Required,
}

impl Default for Policy {
    fn default() -> Self {
        Policy {
            every_s: DEFAULT_EVERY_S,
            every_steps: None,
            resume: Resume::No,
        }
    }
}

impl Policy {
    /// Check the intervals.
    pub fn validate(&self) -> Result<()> {
        if !(self.every_s.is_finite() && self.every_s >= 0.0) {
            bail!(
                "--checkpoint-every-s = {} must be a finite number of seconds >= 0",
                self.every_s
            );
        }
        if self.every_steps == Some(0) {
            bail!("--checkpoint-every-steps = 0 must be >= 1");
        }
        Ok(())
    }
}

/// A run stopped by Ctrl-C (SIGINT) or SIGTERM after writing its checkpoint (exit status
/// 128 + the signal: 130 or 143).
#[derive(Debug, thiserror::Error)]
#[error(
    "interrupted ({}) at step {step}; checkpoint written to {}: continue with `riedel sim {config} --out {out} --resume` (or run the same sweep again)",
    if *signal == SIGTERM { "SIGTERM" } else { "Ctrl-C" },
    path.display()
)]
pub struct Interrupted {
    /// Step at which the run stopped [-].
    pub step: u64,
    /// The checkpoint.
    pub path: PathBuf,
    /// The config, as given.
    pub config: String,
    /// The run folder, as given.
    pub out: String,
    /// The signal that stopped it.
    pub signal: i32,
}

impl Interrupted {
    /// 128 + the signal, as shells report a process ended by it.
    pub fn exit_code(&self) -> u8 {
        (128 + self.signal).clamp(0, 255) as u8
    }
}

pub use signal_hook::consts::{SIGINT, SIGTERM};

/// The signal that asked the run to stop, 0 while none did.
pub struct StopRequest {
    flag: Arc<AtomicBool>,
    which: Arc<AtomicUsize>,
}

impl StopRequest {
    /// Whether a stop was asked.
    pub fn asked(&self) -> bool {
        self.flag.load(Ordering::Relaxed)
    }

    /// The signal (SIGINT or SIGTERM) that asked it.
    pub fn signal(&self) -> i32 {
        match self.which.load(Ordering::Relaxed) {
            0 => SIGINT,
            s => s as i32,
        }
    }
}

/// After the last step: a thread that ends the process with 130/143 (and the [`Interrupted`]
/// message) as soon as a stop is asked, while the run measures and writes. The run's last-step
/// checkpoint is on disk before it starts, and its output set is not committed, so the next
/// start finds the checkpoint and no half-written set (`riedel::io::recover`). Stops watching
/// when dropped.
pub struct StopWatch {
    done: Arc<AtomicBool>,
    handle: Option<std::thread::JoinHandle<()>>,
}

impl StopWatch {
    /// Watch `stop` for the run `out` of `config` stopped at `step`, checkpoint `path`.
    pub fn start(stop: StopRequest, path: PathBuf, config: String, out: String, step: u64) -> Self {
        let done = Arc::new(AtomicBool::new(false));
        let d = done.clone();
        let handle = std::thread::spawn(move || {
            while !d.load(Ordering::Relaxed) {
                if stop.asked() {
                    let i = Interrupted {
                        step,
                        path,
                        config,
                        out,
                        signal: stop.signal(),
                    };
                    eprintln!("riedel: {i} (it had stepped to the end; the measurement is redone)");
                    std::process::exit(i32::from(i.exit_code()));
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
        });
        StopWatch {
            done,
            handle: Some(handle),
        }
    }
}

impl Drop for StopWatch {
    fn drop(&mut self) {
        self.done.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// The stop request that Ctrl-C (SIGINT) and SIGTERM (Slurm's `scancel`, a time limit) raise.
/// The first signal sets it (the run stops at the next step boundary, writes its checkpoint and
/// exits 128 + the signal); a second one while it is set ends the process at once.
pub fn stop_request() -> StopRequest {
    static FLAGS: OnceLock<(Arc<AtomicBool>, Arc<AtomicUsize>)> = OnceLock::new();
    let (flag, which) = FLAGS.get_or_init(|| {
        let f = Arc::new(AtomicBool::new(false));
        let w = Arc::new(AtomicUsize::new(0));
        for sig in [SIGINT, SIGTERM] {
            // Order matters: the conditional shutdown sees the flag before this signal sets it.
            let _ = signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, f.clone());
            let _ = signal_hook::flag::register_usize(sig, w.clone(), sig as usize);
            let _ = signal_hook::flag::register(sig, f.clone());
        }
        (f, w)
    });
    StopRequest {
        flag: flag.clone(),
        which: which.clone(),
    }
}

/// Encode a checkpoint: header, digest, payload.
pub fn encode(c: &Checkpoint) -> Result<Vec<u8>> {
    use sha2::Digest as _;
    let payload = postcard::to_stdvec(c).context("cannot encode the checkpoint")?;
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&sha2::Sha256::digest(&payload));
    out.extend(payload);
    Ok(out)
}

/// Write `c` to `dir/checkpoint.bin` now (atomically, outside the run's output set).
pub fn write(dir: &Path, c: &Checkpoint) -> Result<PathBuf> {
    let p = dir.join(FILE);
    crate::io::write_now(&p, &encode(c)?)?;
    Ok(p)
}

/// Read the checkpoint at `path` and check that it belongs to the run `run_sha256` and to this
/// riedel: an error naming the file and what differs otherwise.
pub fn read(path: &Path, run_sha256: &str) -> Result<Checkpoint> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    decode(&bytes, run_sha256).with_context(|| format!("{}", path.display()))
}

/// [`read`] on bytes. A digest mismatch or a payload that does not decode is [`Corrupt`]; a
/// checkpoint of another run, riedel or layout is an ordinary error.
pub fn decode(bytes: &[u8], run_sha256: &str) -> Result<Checkpoint> {
    use sha2::Digest as _;
    if bytes.len() >= MAGIC_V1.len() && &bytes[..MAGIC_V1.len()] == MAGIC_V1 {
        bail!("a checkpoint of the first layout (no digest), written by an older riedel");
    }
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(Corrupt("not a riedel checkpoint (no RIEDELC2 header)".into()).into());
    }
    let rest = &bytes[MAGIC.len()..];
    if rest.len() < 32 {
        return Err(Corrupt(format!(
            "{} bytes: cut short before its digest",
            bytes.len()
        ))
        .into());
    }
    let (digest, payload) = rest.split_at(32);
    if sha2::Sha256::digest(payload).as_slice() != digest {
        return Err(Corrupt(
            "its SHA-256 does not match its payload (the file changed after it was written)".into(),
        )
        .into());
    }
    let c: Checkpoint =
        postcard::from_bytes(payload).map_err(|e| Corrupt(format!("does not decode: {e}")))?;
    if c.format != FORMAT {
        bail!(
            "checkpoint format {} is not this riedel's ({FORMAT}): delete it to start the run again from step 0",
            c.format
        );
    }
    let ours = env!("CARGO_PKG_VERSION");
    if c.riedel_version != ours {
        bail!(
            "written by riedel {}, this is riedel {ours}: a checkpoint continues only on the engine that wrote it",
            c.riedel_version
        );
    }
    if c.run_sha256 != run_sha256 {
        bail!(
            "belongs to another run (config, seed or generator): its hash is {}, this run's is {run_sha256}",
            c.run_sha256
        );
    }
    if c.progress.is_empty() && c.state.drive_start_s.is_some() {
        return Err(Corrupt("the drive started but no progress row is stored".into()).into());
    }
    Ok(c)
}
