//! The simulation: state, bonds, contacts and the step pipeline.

use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::bonds::{Bond, Break, Kinematics, PairForce, bond_energy, bond_forces};
use super::contacts::{Contact, Pending, contact_energy, contact_force};
use super::cracks::{CrackEvent, CrackKind};
use super::error::DemError;
use super::grid;
use super::integrate::{Adjacency, PairOutputs, chunk_len, gather_and_integrate};
use super::math::V3;
use super::order;
use super::params::{LawConsts, Material, SimParams};
use super::particles::{GroupMotion, Particles};
use super::setup;

/// Most pairs per parallel task.
const PAIR_CHUNK: usize = 1024;

/// Fewest pending contacts that trigger a flush ([`Sim`], "Broken bonds").
const PENDING_MIN: usize = 256;

/// One parallel task of the law pass: a run of bonds (with the index of its first) or of
/// contacts, and their scratch.
enum LawTask<'a> {
    Bonds(u32, &'a mut [Bond], &'a mut [PairForce]),
    Contacts(&'a mut [Contact], &'a mut [PairForce]),
}

impl LawTask<'_> {
    /// The first particle of the task's first pair.
    fn first_i(&self) -> u32 {
        match self {
            LawTask::Bonds(_, b, _) => b[0].i,
            LawTask::Contacts(c, _) => c[0].i,
        }
    }
}

/// Wall time spent in each stage, summed over the steps.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageTimers {
    /// Contact list rebuilds.
    pub rebuild: Duration,
    /// Bond and contact laws (one parallel pass).
    pub laws: Duration,
    /// Law of the contacts made by breaks since the last flush (serial).
    pub pending: Duration,
    /// Gather and integration.
    pub integrate: Duration,
    /// Removing broken bonds, making contacts.
    pub breaks: Duration,
}

/// Everything of a [`Sim`] that changes as it steps: what a checkpoint holds. The parts fixed
/// at set-up (material, parameters, radii, masses, groups of the particles, the stored order)
/// are rebuilt from the config by the same set-up and checked against the state on
/// [`Sim::restore`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimState {
    /// Particles [-] (checked).
    pub n_particles: usize,
    /// Σ radii [m] (checked: the same packing in the same order).
    pub radius_sum_m: f64,
    /// Time step [s] (checked).
    pub dt_s: f64,
    /// Positions [m].
    pub pos: Vec<V3>,
    /// Velocities [m/s].
    pub vel: Vec<V3>,
    /// Angular velocities [rad/s].
    pub ang_vel: Vec<V3>,
    /// Forces of the last step [N].
    pub force: Vec<V3>,
    /// Torques of the last step [N·m].
    pub torque: Vec<V3>,
    /// Group motions (the driver changes them).
    pub groups: Vec<GroupMotion>,
    /// Bonds, dead ones in place.
    pub bonds: Vec<Bond>,
    /// Dead bonds [-].
    pub n_dead: usize,
    /// Contact candidates.
    pub contacts: Vec<Contact>,
    /// Pending contacts, in break order.
    pub pending: Vec<Contact>,
    /// Positions at the last contact-list rebuild [m].
    pub pos_ref: Vec<V3>,
    /// Whether the next step rebuilds the contact list.
    pub rebuild: bool,
    /// Flush threshold ([`Sim::set_flush_limit`]).
    pub flush_limit: Option<usize>,
    /// Steps done [-].
    pub step: u64,
    /// Simulated time [s].
    pub time_s: f64,
    /// Tensile cracks [-].
    pub cracks_tensile: u64,
    /// Shear cracks [-].
    pub cracks_shear: u64,
    /// Σ bonds over steps [-].
    pub bond_steps: u64,
    /// Contact-list rebuilds [-].
    pub n_rebuilds: u64,
    /// Flushes [-].
    pub n_flushes: u64,
    /// Stage wall times so far.
    pub timers: StageTimers,
    /// Spheres held where they were found far outside the others ([`Sim::held`]): (index,
    /// position [m]).
    pub held: Vec<(u32, V3)>,
}

/// A bonded-particle simulation.
///
/// Built by [`Sim::new`], which stores the particles along a Morton curve (unless
/// `params.spatial_order` is false; [`Sim::input_index`] maps back), bonds every pair within
/// γ_int·(Ri + Rj) and refuses an unsafe time step; advanced by [`Sim::step`]. The particle
/// state and the group motions are public so that experiment drivers can read them and change
/// the motions between steps; bonds and contacts are read through [`Sim::bonds`] and
/// [`Sim::contacts`] and cut with [`Sim::cut_bonds`].
///
/// # Broken bonds
/// A bond that breaks is marked dead in place (it exerts no force from the next step on) and
/// its pair joins a short list of *pending* contacts, evaluated serially after the parallel
/// laws and added last to each particle's sum. Both are folded into the sorted bond and contact
/// lists together (a *flush*: O(bonds + contacts)) when the pending list reaches
/// max(256, (bonds + contacts)/512) or before a contact-list rebuild. Rebuilding the lists on
/// every step with a break cost 16 % of a one-thread shear-box run and capped two threads at
/// 1.7×; the flush policy depends on counts only, so the state stays bit-identical for any
/// number of threads.
pub struct Sim {
    /// Material (Table 1).
    pub material: Material,
    /// Integration parameters.
    pub params: SimParams,
    /// Particle state.
    pub particles: Particles,
    /// Motion of each group; `particles.group` indexes it. Group 0 is free by convention.
    pub groups: Vec<GroupMotion>,
    /// Bonds sorted by (i, j), some of them dead (broken) until the next flush.
    bonds: Vec<Bond>,
    /// Dead bonds in `bonds` [-].
    n_dead: usize,
    /// Contact candidates (active or not), sorted by (i, j).
    contacts: Vec<Contact>,
    /// Contacts made by breaks since the last flush, in break order, and their force sums.
    pending: Pending,
    /// Steps done [-].
    pub step: u64,
    /// Simulated time [s].
    pub time_s: f64,
    /// Bonds broken in tension so far [-].
    pub cracks_tensile: u64,
    /// Bonds broken in shear so far [-].
    pub cracks_shear: u64,
    /// Σ over steps of the bonds at that step (for ns per bond-step) [-].
    pub bond_steps: u64,
    /// Bonds created at set-up [-].
    pub n_bonds_initial: usize,
    /// Critical time step √(m/k) at set-up [s].
    pub dt_critical_s: f64,
    /// Contact-list rebuilds done [-].
    pub n_rebuilds: u64,
    /// Flushes of the broken bonds into the sorted lists ([`Sim`], "Broken bonds") [-].
    pub n_flushes: u64,
    /// Spheres held still where a contact-list rebuild found them far outside the others
    /// (index, position [m]); see [`Sim::held`].
    held: Vec<(u32, V3)>,
    /// Per-stage wall times.
    pub timers: StageTimers,
    law: LawConsts,
    skin_m: f64,
    pos_ref: Vec<V3>,
    bond_out: Vec<PairForce>,
    contact_out: Vec<PairForce>,
    bond_adj: Adjacency,
    contact_adj: Adjacency,
    rebuild: bool,
    /// Index in the input packing of each stored particle.
    input_index: Vec<u32>,
    /// Flush threshold set by [`Sim::set_flush_limit`].
    flush_limit: Option<usize>,
}

impl Sim {
    /// Bond every pair within γ_int·(Ri + Rj), check dt against the critical step, and find the
    /// contact candidates. `groups` must cover every `particles.group` (empty = one free group).
    pub fn new(
        material: Material,
        params: SimParams,
        particles: Particles,
        mut groups: Vec<GroupMotion>,
    ) -> Result<Self, DemError> {
        material.validate()?;
        params.validate()?;
        if groups.is_empty() {
            groups.push(GroupMotion::FREE);
        }
        if let Some((k, &g)) = particles
            .group
            .iter()
            .enumerate()
            .find(|(_, g)| **g as usize >= groups.len())
        {
            return Err(DemError::invalid(
                format!("group of particle {k}"),
                g,
                format!("must be < {} (the number of groups)", groups.len()),
            ));
        }
        let (particles, input_index) = if params.spatial_order {
            let (_, r_mean, _) = particles.radius_stats();
            let order = order::morton_order(&particles.pos, 2.0 * r_mean);
            (particles.permuted(&order), order)
        } else {
            let n = particles.len() as u32;
            (particles, (0..n).collect())
        };
        let bonds = setup::create_bonds(&particles, &material);
        let (dt_crit, particle) = setup::critical_time_step(&particles, &bonds, &material);
        if params.dt_s > params.max_dt_fraction * dt_crit {
            return Err(DemError::UnsafeTimeStep {
                dt_s: params.dt_s,
                critical_s: dt_crit,
                particle: input_index[particle as usize],
            });
        }
        let (_, r_mean, _) = particles.radius_stats();
        let skin_m = if params.skin_m > 0.0 {
            params.skin_m
        } else {
            0.3 * r_mean
        };
        let n = particles.len();
        let mut sim = Sim {
            law: material.law(),
            material,
            params,
            groups,
            n_bonds_initial: bonds.len(),
            bond_adj: Adjacency::build(n, bonds.iter().map(|b| (b.i, b.j))),
            bond_out: vec![PairForce::default(); bonds.len()],
            bonds,
            n_dead: 0,
            contacts: Vec::new(),
            pending: Pending::new(n),
            step: 0,
            time_s: 0.0,
            cracks_tensile: 0,
            cracks_shear: 0,
            bond_steps: 0,
            dt_critical_s: dt_crit,
            n_rebuilds: 0,
            held: Vec::new(),
            timers: StageTimers::default(),
            skin_m,
            pos_ref: particles.pos.clone(),
            contact_out: Vec::new(),
            contact_adj: Adjacency::default(),
            particles,
            rebuild: true,
            input_index,
            flush_limit: None,
            n_flushes: 0,
        };
        sim.rebuild_contacts();
        Ok(sim)
    }

    /// The state that stepping changes, for a checkpoint ([`SimState`]).
    pub fn state(&self) -> SimState {
        let p = &self.particles;
        SimState {
            n_particles: p.len(),
            radius_sum_m: p.radius.iter().sum(),
            dt_s: self.params.dt_s,
            pos: p.pos.clone(),
            vel: p.vel.clone(),
            ang_vel: p.ang_vel.clone(),
            force: p.force.clone(),
            torque: p.torque.clone(),
            groups: self.groups.clone(),
            bonds: self.bonds.clone(),
            n_dead: self.n_dead,
            contacts: self.contacts.clone(),
            pending: self.pending.contacts.clone(),
            pos_ref: self.pos_ref.clone(),
            rebuild: self.rebuild,
            flush_limit: self.flush_limit,
            step: self.step,
            time_s: self.time_s,
            cracks_tensile: self.cracks_tensile,
            cracks_shear: self.cracks_shear,
            bond_steps: self.bond_steps,
            n_rebuilds: self.n_rebuilds,
            n_flushes: self.n_flushes,
            timers: self.timers,
            held: self.held.clone(),
        }
    }

    /// Continue from `s`, taken by [`Sim::state`] of a simulation set up the same way (same
    /// packing, material, parameters and groups): afterwards this simulation steps exactly as
    /// the one the state was taken from would have. Refuses a state of another set-up.
    pub fn restore(&mut self, s: SimState) -> Result<(), DemError> {
        let n = self.particles.len();
        let radius_sum: f64 = self.particles.radius.iter().sum();
        let mismatch = |what: &str, v: String| {
            Err(DemError::invalid(
                "checkpoint",
                v,
                format!("{what} differs from this run's set-up: not a state of this run"),
            ))
        };
        if s.n_particles != n {
            return mismatch("the particle count", s.n_particles.to_string());
        }
        if s.radius_sum_m.to_bits() != radius_sum.to_bits() {
            return mismatch("the packing (Σ radii)", format!("{:e} m", s.radius_sum_m));
        }
        if s.dt_s.to_bits() != self.params.dt_s.to_bits() {
            return mismatch("the time step", format!("{:e} s", s.dt_s));
        }
        if s.groups.len() != self.groups.len() {
            return mismatch("the number of groups", s.groups.len().to_string());
        }
        for (what, len) in [
            ("positions", s.pos.len()),
            ("velocities", s.vel.len()),
            ("angular velocities", s.ang_vel.len()),
            ("forces", s.force.len()),
            ("torques", s.torque.len()),
            ("reference positions", s.pos_ref.len()),
        ] {
            if len != n {
                return mismatch(what, format!("{len} rows"));
            }
        }
        let pair_ok = |i: u32, j: u32| i < j && (j as usize) < n;
        if let Some(b) = s.bonds.iter().find(|b| !pair_ok(b.i, b.j)) {
            return mismatch("a bond", format!("({}, {})", b.i, b.j));
        }
        if let Some(c) = s
            .contacts
            .iter()
            .chain(&s.pending)
            .find(|c| !pair_ok(c.i, c.j))
        {
            return mismatch("a contact", format!("({}, {})", c.i, c.j));
        }
        let p = &mut self.particles;
        p.pos = s.pos;
        p.vel = s.vel;
        p.ang_vel = s.ang_vel;
        p.force = s.force;
        p.torque = s.torque;
        self.groups = s.groups;
        self.bonds = s.bonds;
        self.n_dead = s.n_dead;
        self.contacts = s.contacts;
        self.pending = Pending::new(n);
        for c in s.pending {
            self.pending.push(c);
        }
        self.pos_ref = s.pos_ref;
        self.rebuild = s.rebuild;
        self.flush_limit = s.flush_limit;
        self.step = s.step;
        self.time_s = s.time_s;
        self.cracks_tensile = s.cracks_tensile;
        self.cracks_shear = s.cracks_shear;
        self.bond_steps = s.bond_steps;
        self.n_rebuilds = s.n_rebuilds;
        self.n_flushes = s.n_flushes;
        self.timers = s.timers;
        if let Some((i, _)) = s.held.iter().find(|(i, _)| *i as usize >= n) {
            return mismatch("a held sphere", i.to_string());
        }
        self.held = s.held;
        self.after_bond_removal();
        self.after_contact_change();
        Ok(())
    }

    /// Verlet skin of the contact list [m].
    pub fn skin_m(&self) -> f64 {
        self.skin_m
    }

    /// Index in the input packing of stored particle `k` (the identity without
    /// `params.spatial_order`).
    pub fn input_index(&self, k: usize) -> u32 {
        self.input_index[k]
    }

    /// The intact bonds, sorted by (i, j) (stored indices).
    pub fn bonds(&self) -> impl Iterator<Item = &Bond> {
        self.bonds.iter().filter(|b| b.is_intact())
    }

    /// Number of intact bonds [-].
    pub fn n_bonds(&self) -> usize {
        self.bonds.len() - self.n_dead
    }

    /// The contact candidates (active or not): the sorted list, then those made by breaks
    /// since the last flush.
    pub fn contacts(&self) -> impl Iterator<Item = &Contact> {
        self.contacts.iter().chain(&self.pending.contacts)
    }

    /// Remove the bonds for which `cut(bond, contact_point)` is true (e.g. a notch); returns how
    /// many. The contact point is Yade's x_i + (Ri − ½·pen)·n at the current positions [m].
    pub fn cut_bonds(&mut self, mut cut: impl FnMut(&Bond, V3) -> bool) -> usize {
        self.flush_breaks();
        let before = self.bonds.len();
        let k = self.kinematics();
        let keep: Vec<bool> = self
            .bonds
            .iter()
            .map(|b| {
                let g = super::bonds::pair_geom(&k, b.i as usize, b.j as usize);
                !cut(b, g.point(k.pos[b.i as usize]))
            })
            .collect();
        let mut it = keep.iter();
        self.bonds.retain(|_| *it.next().unwrap());
        let removed = before - self.bonds.len();
        if removed > 0 {
            self.after_bond_removal();
            self.rebuild = true;
        }
        removed
    }

    /// Fold the dead bonds and the pending contacts into the sorted lists (bit-neutral for the
    /// bonds: a dead bond only ever added +0 to its particles' sums).
    fn flush_breaks(&mut self) {
        if self.n_dead > 0 || !self.pending.contacts.is_empty() {
            self.n_flushes += 1;
        }
        if self.n_dead > 0 {
            self.bonds.retain(|b| b.is_intact());
            self.n_dead = 0;
            self.after_bond_removal();
        }
        if self.pending.contacts.is_empty() {
            return;
        }
        let mut new = self.pending.take();
        new.sort_unstable_by_key(|c| (c.i, c.j));
        let old = std::mem::take(&mut self.contacts);
        let mut merged = Vec::with_capacity(old.len() + new.len());
        let (mut a, mut b) = (old.into_iter().peekable(), new.into_iter().peekable());
        loop {
            let take_a = match (a.peek(), b.peek()) {
                (Some(x), Some(y)) => (x.i, x.j) < (y.i, y.j),
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (None, None) => break,
            };
            merged.push(if take_a {
                a.next().unwrap()
            } else {
                b.next().unwrap()
            });
        }
        self.contacts = merged;
        self.after_contact_change();
    }

    /// Pending contacts that trigger a flush [-].
    fn pending_limit(&self) -> usize {
        self.flush_limit
            .unwrap_or_else(|| PENDING_MIN.max((self.bonds.len() + self.contacts.len()) / 512))
    }

    /// Flush the broken bonds once this many pending contacts are listed (`None`: the default
    /// policy; `Some(1)`: after every step with a break, as a list rebuilt at once would be).
    /// For tests and benchmarks of the bookkeeping.
    pub fn set_flush_limit(&mut self, pending: Option<usize>) {
        self.flush_limit = pending;
    }

    /// Cut every bond joining a particle with x < `x0_m` to one with x > `x0_m` whose contact
    /// point lies below `z_max_m` (the shear box's basal notch); returns how many [-].
    pub fn notch_plane_x(&mut self, x0_m: f64, z_max_m: f64) -> usize {
        let pos = self.particles.pos.clone();
        self.cut_bonds(|b, cp| {
            let (xi, xj) = (pos[b.i as usize][0], pos[b.j as usize][0]);
            ((xi < x0_m && xj > x0_m) || (xi > x0_m && xj < x0_m)) && cp[2] < z_max_m
        })
    }

    fn kinematics(&self) -> Kinematics<'_> {
        Kinematics {
            pos: &self.particles.pos,
            vel: &self.particles.vel,
            ang_vel: &self.particles.ang_vel,
            radius: &self.particles.radius,
            dt: self.params.dt_s,
        }
    }

    fn after_bond_removal(&mut self) {
        self.bond_adj =
            Adjacency::build(self.particles.len(), self.bonds.iter().map(|b| (b.i, b.j)));
        self.bond_out.resize(self.bonds.len(), PairForce::default());
    }

    fn after_contact_change(&mut self) {
        self.contact_adj = Adjacency::build(
            self.particles.len(),
            self.contacts.iter().map(|c| (c.i, c.j)),
        );
        self.contact_out
            .resize(self.contacts.len(), PairForce::default());
    }

    /// Rebuild the contact candidates: pairs within Ri + Rj + skin that are not bonded, plus the
    /// active contacts (whatever their distance), keeping the state of those already listed.
    fn rebuild_contacts(&mut self) {
        self.hold_far_out();
        let p = &self.particles;
        let pairs = grid::pairs_within(&p.pos, &p.radius, 1.0, self.skin_m);
        let mut bi = self.bonds.iter().map(|b| (b.i, b.j)).peekable();
        let mut old = self.contacts.iter().peekable();
        let mut out = Vec::with_capacity(pairs.len());
        let push_old_before = |key: (u32, u32),
                               old: &mut std::iter::Peekable<std::slice::Iter<Contact>>,
                               out: &mut Vec<Contact>| {
            while let Some(c) = old.peek() {
                if (c.i, c.j) < key {
                    if c.active {
                        out.push(**c);
                    }
                    old.next();
                } else {
                    break;
                }
            }
        };
        for key in pairs {
            while bi.peek().is_some_and(|b| *b < key) {
                bi.next();
            }
            if bi.peek() == Some(&key) {
                continue;
            }
            push_old_before(key, &mut old, &mut out);
            match old.peek() {
                Some(c) if (c.i, c.j) == key => {
                    out.push(**c);
                    old.next();
                }
                _ => out.push(Contact::candidate(key.0, key.1)),
            }
        }
        push_old_before((u32::MAX, u32::MAX), &mut old, &mut out);
        self.contacts = out;
        self.after_contact_change();
        self.pos_ref.copy_from_slice(&self.particles.pos);
        self.rebuild = false;
        self.n_rebuilds += 1;
    }

    /// Hold still, from now on, every free sphere found far outside the others
    /// ([`crate::dem::grid::far_out`]: one that fell out through the base or was flung off).
    /// Such a sphere touches nothing, so holding it changes no force on the others; left free,
    /// it kept falling and its displacement forced a contact-list rebuild at almost every step
    /// (28 380 rebuilds in 32 215 steps of earth_T30km seed 2).
    fn hold_far_out(&mut self) {
        let p = &mut self.particles;
        for i in grid::far_out(&p.pos) {
            let g = &self.groups[p.group[i] as usize];
            if *g != GroupMotion::FREE || self.held.iter().any(|(h, _)| *h as usize == i) {
                continue;
            }
            p.vel[i] = [0.0; 3];
            p.ang_vel[i] = [0.0; 3];
            self.held.push((i as u32, p.pos[i]));
        }
    }

    /// Spheres held still since a contact-list rebuild found them far outside the others, in
    /// the order found: (index in storage order, position [m]). Empty in a sound run.
    pub fn held(&self) -> &[(u32, V3)] {
        &self.held
    }

    /// Advance one step; crack events of this step are pushed onto `cracks`. Never does I/O.
    ///
    /// Stages: contact-list rebuild (when needed) → bond law → contact law → gather and
    /// integrate → broken bonds removed and turned into contacts → periodic finiteness check.
    pub fn step(&mut self, cracks: &mut Vec<CrackEvent>) -> Result<(), DemError> {
        let t0 = Instant::now();
        if self.rebuild {
            self.flush_breaks();
            self.rebuild_contacts();
        }
        let t1 = Instant::now();
        let law = self.law;
        let broken: Vec<(u32, Break)> = {
            let k = Kinematics {
                pos: &self.particles.pos,
                vel: &self.particles.vel,
                ang_vel: &self.particles.ang_vel,
                radius: &self.particles.radius,
                dt: self.params.dt_s,
            };
            // one parallel pass over the bonds' and the contacts' chunks (one fork-join for
            // both laws instead of two), in the order of their first particle: both lists are sorted by
            // i, so each thread's share of the tasks is one region of the Morton-ordered
            // particles, the one it will also gather and integrate
            let bc = chunk_len(self.bonds.len(), PAIR_CHUNK);
            let cc = chunk_len(self.contacts.len(), PAIR_CHUNK);
            let n_tasks = self.bonds.len().div_ceil(bc) + self.contacts.len().div_ceil(cc);
            let mut bond_tasks = (self.bonds.chunks_mut(bc))
                .zip(self.bond_out.chunks_mut(bc))
                .enumerate()
                .map(|(c, (b, o))| LawTask::Bonds((c * bc) as u32, b, o))
                .peekable();
            let mut contact_tasks = (self.contacts.chunks_mut(cc))
                .zip(self.contact_out.chunks_mut(cc))
                .map(|(c, o)| LawTask::Contacts(c, o))
                .peekable();
            let mut tasks: Vec<LawTask> = Vec::with_capacity(n_tasks);
            loop {
                let next = match (bond_tasks.peek(), contact_tasks.peek()) {
                    (Some(b), Some(c)) if b.first_i() <= c.first_i() => bond_tasks.next(),
                    (Some(_), Some(_)) => contact_tasks.next(),
                    (Some(_), None) => bond_tasks.next(),
                    (None, _) => contact_tasks.next(),
                };
                match next {
                    Some(t) => tasks.push(t),
                    None => break,
                }
            }
            let broken = tasks
                .into_par_iter()
                .flat_map_iter(|task| {
                    let mut v = Vec::new();
                    match task {
                        LawTask::Bonds(base, bs, outs) => {
                            bond_forces(bs, outs, &k, &law, base, &mut v)
                        }
                        LawTask::Contacts(cs, outs) => {
                            for (c, o) in cs.iter_mut().zip(outs.iter_mut()) {
                                *o = contact_force(c, &k, &law);
                            }
                        }
                    }
                    v
                })
                .collect();
            self.timers.laws += t1.elapsed();
            let t2 = Instant::now();
            self.pending.forces(&k, &law);
            self.timers.pending += t2.elapsed();
            broken
        };
        let t3 = Instant::now();
        let out = PairOutputs {
            bond_out: &self.bond_out,
            bond_adj: &self.bond_adj,
            contact_out: &self.contact_out,
            contact_adj: &self.contact_adj,
            pending: &self.pending,
        };
        let max_d2 = gather_and_integrate(
            &mut self.particles,
            &self.groups,
            &out,
            &self.pos_ref,
            &self.params,
        );
        for &(i, x) in &self.held {
            let i = i as usize;
            self.particles.pos[i] = x;
            self.particles.vel[i] = [0.0; 3];
            self.particles.ang_vel[i] = [0.0; 3];
        }
        let half_skin = 0.5 * self.skin_m;
        if max_d2 > half_skin * half_skin {
            self.rebuild = true;
        }
        let t4 = Instant::now();
        self.timers.integrate += t4 - t3;
        self.bond_steps += self.n_bonds() as u64;
        if !broken.is_empty() {
            self.apply_breaks(&broken, cracks);
        }
        self.timers.breaks += t4.elapsed();
        self.timers.rebuild += t1 - t0;
        self.step += 1;
        self.time_s += self.params.dt_s;
        if self.step.is_multiple_of(self.params.finite_check_every) {
            self.check_finite()?;
        }
        Ok(())
    }

    /// Run `n` steps.
    pub fn run(&mut self, n: u64, cracks: &mut Vec<CrackEvent>) -> Result<(), DemError> {
        for _ in 0..n {
            self.step(cracks)?;
        }
        Ok(())
    }

    /// Record the breaks of this step, mark their bonds dead and make their pairs pending
    /// contacts (a frictional contact after a shear break, a candidate after a tensile one);
    /// flush when the pending list is full.
    fn apply_breaks(&mut self, broken: &[(u32, Break)], cracks: &mut Vec<CrackEvent>) {
        for (idx, brk) in broken {
            let b = &mut self.bonds[*idx as usize];
            let (ri, rj) = (
                self.particles.radius[b.i as usize],
                self.particles.radius[b.j as usize],
            );
            cracks.push(CrackEvent {
                step: self.step,
                time_s: self.time_s,
                x_m: brk.point[0],
                y_m: brk.point[1],
                z_m: brk.point[2],
                kind: brk.kind,
                size_m: 0.5 * (ri + rj),
                nx: brk.normal[0],
                ny: brk.normal[1],
                nz: brk.normal[2],
                energy_j: brk.energy_j,
                i: self.input_index[b.i as usize],
                j: self.input_index[b.j as usize],
            });
            let contact = match brk.kind {
                CrackKind::Tensile => {
                    self.cracks_tensile += 1;
                    Contact::candidate(b.i, b.j)
                }
                CrackKind::Shear => {
                    self.cracks_shear += 1;
                    Contact {
                        i: b.i,
                        j: b.j,
                        pen0: b.pen0,
                        kn: self.material.kn(ri, rj),
                        shear: b.shear,
                        active: true,
                    }
                }
            };
            b.kill();
            self.n_dead += 1;
            self.pending.push(contact);
        }
        if self.pending.contacts.len() >= self.pending_limit() {
            self.flush_breaks();
        }
    }

    /// Return the first non-finite particle as an error.
    pub fn check_finite(&self) -> Result<(), DemError> {
        let p = &self.particles;
        for k in 0..p.len() {
            let bad = |v: &V3| !v.iter().all(|c| c.is_finite());
            let quantity = if bad(&p.pos[k]) {
                "position"
            } else if bad(&p.vel[k]) {
                "velocity"
            } else if bad(&p.ang_vel[k]) {
                "angular velocity"
            } else {
                continue;
            };
            return Err(DemError::NonFinite {
                step: self.step,
                particle: self.input_index[k],
                quantity,
            });
        }
        Ok(())
    }

    /// Elastic energy in bonds and active contacts [J].
    pub fn elastic_energy(&self) -> f64 {
        let k = self.kinematics();
        self.bonds()
            .map(|b| bond_energy(b, &k, &self.law))
            .sum::<f64>()
            + self
                .contacts()
                .map(|c| contact_energy(c, &k, &self.law))
                .sum::<f64>()
    }

    /// Number of active frictional contacts [-].
    pub fn n_active_contacts(&self) -> usize {
        self.contacts().filter(|c| c.active).count()
    }

    /// Bytes held by the particle state and its per-particle workspace: state and reference
    /// position, the two offset arrays of each of the bond and contact adjacencies, the
    /// pending-contact slot and the input index [B].
    pub fn bytes_particles(&self) -> usize {
        let n = self.particles.len();
        n * (5 * 24 + 3 * 8 + 2) + n * 24 + 2 * 2 * 4 * (n + 1) + 2 * 4 * n
    }

    /// Bytes per bond: the bond (40 B), its scratch (56 B) and its adjacency entry (4 B) [B].
    pub fn bytes_per_bond() -> usize {
        std::mem::size_of::<Bond>() + std::mem::size_of::<PairForce>() + 4
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::packing::{GenerateSpec, generate};
    use rand::Rng as _;

    fn pair_sim(dt: f64, damping: f64) -> Sim {
        let r = 1e-3;
        let p = Particles::new(
            vec![[0.0; 3], [2.0 * r, 0.0, 0.0]],
            vec![r, 1.5 * r],
            2500.0,
        )
        .unwrap();
        let params = SimParams {
            dt_s: dt,
            damping,
            ..SimParams::default()
        };
        Sim::new(Material::default(), params, p, vec![]).unwrap()
    }

    #[test]
    fn bonded_pair_oscillates_at_sqrt_kn_over_m_eff() {
        let mut s = pair_sim(1e-9, 0.0);
        assert_eq!(s.bonds.len(), 1);
        let kn = s.material.kn(s.particles.radius[0], s.particles.radius[1]);
        let (m1, m2) = (s.particles.mass(0), s.particles.mass(1));
        let period = 2.0 * std::f64::consts::PI * (m1 * m2 / (m1 + m2) / kn).sqrt();
        s.params.dt_s = period / 400.0;
        let d_eq = 2e-3;
        s.particles.pos[1][0] += 1e-8; // small stretch, far from the tensile limit
        let mut cracks = Vec::new();
        let mut crossings = Vec::new();
        let mut prev = s.particles.pos[1][0] - s.particles.pos[0][0] - d_eq;
        for _ in 0..4000 {
            s.step(&mut cracks).unwrap();
            let x = s.particles.pos[1][0] - s.particles.pos[0][0] - d_eq;
            if prev > 0.0 && x <= 0.0 {
                crossings.push(s.time_s - s.params.dt_s * x / (x - prev));
            }
            prev = x;
        }
        assert!(cracks.is_empty());
        assert!(crossings.len() >= 8);
        let measured =
            (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        assert!(
            (measured / period - 1.0).abs() < 2e-4,
            "period {measured} vs {period}"
        );
    }

    #[test]
    fn critical_dt_is_enforced() {
        let s = pair_sim(1e-9, 0.4);
        let crit = s.dt_critical_s;
        let r = 1e-3;
        let p = Particles::new(
            vec![[0.0; 3], [2.0 * r, 0.0, 0.0]],
            vec![r, 1.5 * r],
            2500.0,
        )
        .unwrap();
        let params = SimParams {
            dt_s: 1.01 * crit,
            ..SimParams::default()
        };
        let e = Sim::new(Material::default(), params, p, vec![])
            .err()
            .unwrap();
        assert!(matches!(e, DemError::UnsafeTimeStep { .. }));
        assert!(e.to_string().starts_with("time step dt = "), "{e}");
    }

    fn cluster(seed: u64) -> Sim {
        let spec = GenerateSpec {
            box_m: [0.012, 0.012, 0.012],
            mean_radius_m: 0.0015,
            radius_spread: 0.3,
            porosity: 0.45,
            seed,
        };
        let (pk, _) = generate(&spec).unwrap();
        let p = Particles::new(pk.pos, pk.radius, 2500.0).unwrap();
        let mut s = Sim::new(
            Material::default(),
            SimParams {
                dt_s: 1.0,
                damping: 0.0,
                max_dt_fraction: 1e9,
                ..SimParams::default()
            },
            p,
            vec![],
        )
        .unwrap();
        randomise(&mut s, seed);
        s
    }

    /// Centres of an n × n × n simple cubic lattice of touching spheres of radius `r` [m].
    fn cubic(n: usize, r: f64) -> Vec<V3> {
        let mut pos = Vec::new();
        for x in 0..n {
            for y in 0..n {
                for z in 0..n {
                    pos.push([x as f64 * 2.0 * r, y as f64 * 2.0 * r, z as f64 * 2.0 * r]);
                }
            }
        }
        pos
    }

    /// A simple cubic lattice of touching equal spheres (bonds have pen₀ = 0, so the branch
    /// vectors of the shear law equal the torque arms and the law is conservative).
    fn lattice(seed: u64) -> Sim {
        let r = 1e-3;
        let pos = cubic(4, r);
        let n = pos.len();
        let p = Particles::new(pos, vec![r; n], 2500.0).unwrap();
        let mut s = Sim::new(
            Material::default(),
            SimParams {
                dt_s: 1e-12,
                damping: 0.0,
                ..SimParams::default()
            },
            p,
            vec![],
        )
        .unwrap();
        randomise(&mut s, seed);
        s
    }

    /// A sphere that falls away from a lattice of 1000 is held still once a rebuild finds it
    /// far out, and its fall stops forcing rebuilds (before: one at almost every step); the
    /// hold survives a checkpoint's state.
    #[test]
    fn a_sphere_fallen_far_out_is_held_and_stops_the_rebuilds() {
        let r = 1e-3;
        let mut pos = cubic(10, r);
        pos.push([0.009, 0.009, -0.005]); // 5 r below the lattice: not yet far out (9 r)
        let n = pos.len();
        let p = Particles::new(pos, vec![r; n], 2500.0).unwrap();
        let params = SimParams {
            dt_s: 1e-12,
            damping: 0.0,
            spatial_order: false,
            ..SimParams::default()
        };
        let mut s = Sim::new(Material::default(), params, p, vec![]).unwrap();
        s.params.dt_s = 0.05 * s.dt_critical_s;
        assert!(s.held().is_empty());
        let last = n - 1;
        // one skin per step downwards: free, it would force a rebuild at every step
        s.particles.vel[last] = [0.0, 0.0, -s.skin_m() / s.params.dt_s];
        let mut cracks = Vec::new();
        let steps_to_far = (0.004 / s.skin_m()).ceil() as u64 + 2;
        s.run(steps_to_far, &mut cracks).unwrap();
        assert_eq!(s.held().len(), 1, "after {steps_to_far} steps");
        assert_eq!(s.held()[0].0 as usize, last);
        let (at, rebuilds) = (s.particles.pos[last], s.n_rebuilds);
        s.run(500, &mut cracks).unwrap();
        assert_eq!(s.particles.pos[last], at);
        assert_eq!(s.particles.vel[last], [0.0; 3]);
        assert!(
            s.n_rebuilds <= rebuilds + 1,
            "{} rebuilds in 500 steps after the hold",
            s.n_rebuilds - rebuilds
        );
        let state = s.state();
        assert_eq!(state.held.len(), 1);
        let mut fresh = Sim::new(
            Material::default(),
            s.params.clone(),
            Particles::new(s.particles.pos.clone(), vec![r; n], 2500.0).unwrap(),
            vec![],
        )
        .unwrap();
        fresh.restore(state).unwrap();
        assert_eq!(fresh.held(), s.held());
    }

    #[test]
    fn energy_is_conserved_without_damping() {
        let mut s = lattice(5);
        assert_eq!(s.bonds.len(), 3 * 4 * 4 * 3);
        assert!(s.bonds.len() > 50, "{} bonds", s.bonds.len());
        let mut cracks = Vec::new();
        let e0 = s.particles.kinetic_energy() + s.elastic_energy();
        let mut worst: f64 = 0.0;
        let mut max_el: f64 = 0.0;
        for _ in 0..40 {
            s.run(100, &mut cracks).unwrap();
            let el = s.elastic_energy();
            max_el = max_el.max(el);
            let e = s.particles.kinetic_energy() + el;
            worst = worst.max((e / e0 - 1.0).abs());
        }
        assert!(cracks.is_empty());
        assert!(max_el > 0.2 * e0, "energy must go through the bonds");
        assert!(worst < 5e-3, "relative energy drift {worst}");
    }

    #[test]
    fn momentum_is_conserved_without_boundaries() {
        let mut s = cluster(9);
        let p0 = s.particles.momentum();
        let scale_p: f64 = (0..s.particles.len())
            .map(|k| s.particles.mass(k) * 1e-3)
            .sum();
        let mut cracks = Vec::new();
        s.run(2000, &mut cracks).unwrap();
        let p1 = s.particles.momentum();
        for a in 0..3 {
            assert!(
                (p1[a] - p0[a]).abs() < 1e-12 * scale_p,
                "axis {a}: {} → {}",
                p0[a],
                p1[a]
            );
        }
    }

    /// dt at 5 % of critical, and seeded random translational [m/s] and angular [rad/s] velocities.
    fn randomise(s: &mut Sim, seed: u64) {
        s.params.dt_s = 0.05 * s.dt_critical_s;
        let mut rng = crate::rng::stream(seed, 1);
        for k in 0..s.particles.len() {
            for a in 0..3 {
                s.particles.vel[k][a] = rng.random_range(-1e-3..1e-3);
                s.particles.ang_vel[k][a] = rng.random_range(-1.0..1.0);
            }
        }
    }
}
