//! The bonded-particle discrete element model (Scholtès & Donzé 2013; Yade's JCFpm).
//!
//! Spheres interact through cohesive **bonds** created once, at set-up, between every pair closer
//! than γ_int·(Ra + Rb), and through frictional **contacts** found later between touching spheres.
//! The laws are the paper's Equations 1–6 (Section 2.1), with the semantics of Yade's
//! `Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM` where the paper is silent (see `docs/dem.md`).
//!
//! # Stages (one call of [`Sim::step`])
//! ```text
//! 0. set-up (Sim::new)   particles stored along a Morton curve (order), bonds, critical dt
//! 1. contacts::rebuild   Verlet list of candidate pairs (cell list), only when a particle moved > skin/2
//! 2. laws                bond law (bonds::bond_forces) and contact law per pair, one parallel
//!                        pass, into per-pair scratch; breaks → CrackEvent
//! 3. pending contacts    pairs broken since the last flush, serially (contacts::Pending)
//! 4. integrate           per particle, in parallel: gather the scratch in a fixed order, Cundall
//!                        damping, leapfrog, prescribed velocities of the particle's group
//! 5. bookkeeping         broken bonds marked dead, their pairs pending contacts; folded into
//!                        the sorted lists when enough are pending or before a rebuild
//! ```
//! No stage uses float atomics and every sum runs in a fixed order: the state after N steps is
//! bit-identical whatever the number of rayon threads.
//!
//! # Conventions
//! - SI units: m, s, kg, N, Pa, J; angles in radians inside (degrees only in configs, `*_deg`).
//! - Pair `(i, j)` with `i < j`; the normal `n = (x_j − x_i)/D` points from i to j.
//! - Penetration `pen = Ri + Rj − D` (negative for distant bonded pairs); `ΔD = pen − pen₀` is
//!   positive in compression; `Fn = kn·ΔD`.
//! - Contact point (Yade's convention) `x_i + (Ri − ½·pen)·n`.
//! - The step loop never does I/O: crack events are pushed into a caller-owned `Vec`.

pub mod bonds;
pub mod contacts;
pub mod cracks;
pub mod error;
pub mod experiment;
pub mod grid;
pub mod integrate;
pub mod math;
pub mod measure;
pub mod order;
pub mod packing;
pub mod packing_v1;
pub mod params;
pub mod particles;
pub mod setup;
pub mod step;
pub mod vtk;
pub mod yade;

pub use bonds::Bond;
pub use contacts::Contact;
pub use cracks::{CrackEvent, CrackKind};
pub use error::DemError;
pub use params::{Material, SimParams};
pub use particles::{GroupMotion, Particles};
pub use step::{Sim, SimState};
