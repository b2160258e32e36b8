//! Per-particle gather of the pair forces and leapfrog integration with Cundall damping.
//!
//! ```text
//! a   = F/m + g                                   (per component; torque/I for the spin)
//! a  ← a·(1 − λ·sign(a·(v + ½·dt·a)))             Cundall local non-viscous damping, λ [-]
//! v  ← v + dt·a     (or the group's prescribed component)
//! x  ← x + dt·v
//! ```
//! Spheres need no orientation: only their spin enters the laws, so none is integrated.

use rayon::prelude::*;

use super::bonds::PairForce;
use super::contacts::Pending;
use super::math::{F2, Real, V3, add, norm2, sign0, sub};
use super::params::SimParams;
use super::particles::{GroupMotion, Particles};

/// Most particles per parallel task.
pub const CHUNK: usize = 512;

/// Items per parallel task for `n` items: about 16 tasks per rayon thread, so that two threads
/// share a small run evenly (6 tasks of 512 particles split 3 : 2.1 on the reference prism),
/// in multiples of 8 (whole lane groups) between 64 and `max`. The split changes no result:
/// every item is computed alone and the outputs are read in item order.
pub fn chunk_len(n: usize, max: usize) -> usize {
    let per = n
        .div_ceil(16 * rayon::current_num_threads())
        .next_multiple_of(8);
    per.clamp(64, max)
}

/// The pairs touching each particle, for a pair list sorted by (i, j).
///
/// The pairs where particle k is the first (i = k) are contiguous in such a list: `own`
/// gives their range, n + 1 offsets. Those where k is the second (j = k) are listed in
/// `entries` (one pair index each, increasing), CSR by `start`. The j-side pairs (i < k) all
/// come before the i-side ones (i = k), so [`Adjacency::of`] yields both in increasing pair
/// order. 4 B per pair + 8 B per particle.
#[derive(Debug, Clone, Default)]
pub struct Adjacency {
    own: Vec<u32>,
    start: Vec<u32>,
    entries: Vec<u32>,
}

impl Adjacency {
    /// Build from the pairs' (i, j), for `n` particles (counting sort, deterministic). Panics
    /// unless i < j < n and the pairs are sorted by i.
    pub fn build(n: usize, pairs: impl Iterator<Item = (u32, u32)> + Clone) -> Self {
        let mut own = vec![0u32; n + 1];
        let mut start = vec![0u32; n + 1];
        let mut prev_i = 0;
        for (i, j) in pairs.clone() {
            assert!(
                i >= prev_i && i < j && (j as usize) < n,
                "pair ({i}, {j}) out of order"
            );
            prev_i = i;
            own[i as usize + 1] += 1;
            start[j as usize + 1] += 1;
        }
        for k in 0..n {
            own[k + 1] += own[k];
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut entries = vec![0u32; start[n] as usize];
        for (p, (_, j)) in pairs.enumerate() {
            entries[fill[j as usize] as usize] = p as u32;
            fill[j as usize] += 1;
        }
        Adjacency {
            own,
            start,
            entries,
        }
    }

    /// Pairs touching particle `k`: (the pairs (·, k), the range of the pairs (k, ·)), both
    /// increasing, the first all below the second.
    #[inline(always)]
    pub fn of(&self, k: usize) -> (&[u32], std::ops::Range<usize>) {
        (
            &self.entries[self.start[k] as usize..self.start[k + 1] as usize],
            self.own[k] as usize..self.own[k + 1] as usize,
        )
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        4 * (self.own.capacity() + self.start.capacity() + self.entries.capacity())
    }
}

/// Add particle `k`'s share of the pair forces `out` to `f` and `t` in increasing pair order;
/// `r` is its radius [m] (the torque arm R − ½·pen).
#[inline(always)]
fn gather(k: usize, r: f64, out: &[PairForce], adj: &Adjacency, f: &mut V3, t: &mut V3) {
    let (as_j, as_i) = adj.of(k);
    for &p in as_j {
        let o = &out[p as usize];
        *f = sub(*f, o.f_i);
        *t = add(*t, o.torque(r));
    }
    for o in &out[as_i] {
        *f = add(*f, o.f_i);
        *t = add(*t, o.torque(r));
    }
}

/// Cundall's factor 1 − λ·sign(x) in two lanes, as the three values it can take: 1 − λ·1,
/// 1 − λ·(−1) and 1 − λ·0 are exactly 1 − λ, 1 + λ and 1, so the lanes give the bits of the
/// scalar formula (a NaN x gives 1, as sign0).
struct Damping {
    pos: F2,
    neg: F2,
}

impl Damping {
    fn new(lambda: f64) -> Self {
        Damping {
            pos: F2::splat(1.0 - lambda * sign0(1.0)),
            neg: F2::splat(1.0 - lambda * sign0(-1.0)),
        }
    }

    #[inline(always)]
    fn factor(&self, x: F2) -> F2 {
        x.sign_select(self.pos, self.neg, F2::splat(1.0))
    }
}

/// The scratch of one step, read by [`gather_and_integrate`].
pub struct PairOutputs<'a> {
    /// Per-bond forces.
    pub bond_out: &'a [PairForce],
    /// Bond adjacency.
    pub bond_adj: &'a Adjacency,
    /// Per-contact forces.
    pub contact_out: &'a [PairForce],
    /// Contact adjacency.
    pub contact_adj: &'a Adjacency,
    /// Contacts made by breaks since the last flush, added last.
    pub pending: &'a Pending,
}

/// Gather each particle's force and torque (stored in `p.force`, `p.torque`), then advance it
/// one step. Returns the largest squared displacement from `pos_ref` [m²].
pub fn gather_and_integrate(
    p: &mut Particles,
    groups: &[GroupMotion],
    out: &PairOutputs,
    pos_ref: &[V3],
    params: &SimParams,
) -> f64 {
    let dt = params.dt_s;
    let lambda = params.damping;
    let grav = params.gravity_m_s2;
    let Particles {
        pos,
        vel,
        ang_vel,
        force,
        torque,
        inv_mass,
        inv_inertia,
        group,
        radius,
    } = p;
    let (inv_mass, inv_inertia, group, radius) = (&*inv_mass, &*inv_inertia, &*group, &*radius);
    let free_group: Vec<bool> = groups.iter().map(|g| *g == GroupMotion::FREE).collect();
    let damp = Damping::new(lambda);
    let (dt2, half_dt2) = (F2::splat(dt), F2::splat(0.5 * dt));
    let chunk = chunk_len(pos.len(), CHUNK);
    (
        pos.par_chunks_mut(chunk),
        vel.par_chunks_mut(chunk),
        ang_vel.par_chunks_mut(chunk),
        force.par_chunks_mut(chunk),
        torque.par_chunks_mut(chunk),
    )
        .into_par_iter()
        .enumerate()
        .map(|(c, (ps, vs, ws, fs, ts))| {
            let mut max_d2: f64 = 0.0;
            let base = c * chunk;
            let gather_k = |k: usize| {
                let idx = base + k;
                let mut f = [0.0; 3];
                let mut t = [0.0; 3];
                let r = radius[idx];
                gather(idx, r, out.bond_out, out.bond_adj, &mut f, &mut t);
                gather(idx, r, out.contact_out, out.contact_adj, &mut f, &mut t);
                if let Some([pf, pt]) = out.pending.sum_of(idx) {
                    f = add(f, *pf);
                    t = add(t, *pt);
                }
                (f, t)
            };
            let free = |k: usize| free_group[group[base + k] as usize];
            let mut k = 0;
            while k < ps.len() {
                if k + 1 < ps.len() && free(k) && free(k + 1) {
                    // two free particles in two lanes, each component as the scalar path
                    let ((f0, t0), (f1, t1)) = (gather_k(k), gather_k(k + 1));
                    fs[k] = f0;
                    ts[k] = t0;
                    fs[k + 1] = f1;
                    ts[k + 1] = t1;
                    let (i0, i1) = (base + k, base + k + 1);
                    let im = F2::new(inv_mass[i0], inv_mass[i1]);
                    let ii = F2::new(inv_inertia[i0], inv_inertia[i1]);
                    for a in 0..3 {
                        let acc = F2::new(f0[a], f1[a]) * im + F2::splat(grav[a]);
                        let v = F2::new(vs[k][a], vs[k + 1][a]);
                        let v = v + dt2 * (acc * damp.factor(acc * (v + half_dt2 * acc)));
                        let x = F2::new(ps[k][a], ps[k + 1][a]) + dt2 * v;
                        [vs[k][a], vs[k + 1][a]] = v.lanes();
                        [ps[k][a], ps[k + 1][a]] = x.lanes();
                        let acc = F2::new(t0[a], t1[a]) * ii;
                        let w = F2::new(ws[k][a], ws[k + 1][a]);
                        let w = w + dt2 * (acc * damp.factor(acc * (w + half_dt2 * acc)));
                        [ws[k][a], ws[k + 1][a]] = w.lanes();
                    }
                    for m in [k, k + 1] {
                        max_d2 = max_d2.max(norm2(sub(ps[m], pos_ref[base + m])));
                    }
                    k += 2;
                    continue;
                }
                let idx = base + k;
                let (f, t) = gather_k(k);
                fs[k] = f;
                ts[k] = t;
                let gm = &groups[group[idx] as usize];
                let (im, ii) = (inv_mass[idx], inv_inertia[idx]);
                for a in 0..3 {
                    match gm.velocity[a] {
                        Some(v) => vs[k][a] = v,
                        None => {
                            let mut acc = f[a] * im + grav[a];
                            acc *= 1.0 - lambda * sign0(acc * (vs[k][a] + 0.5 * dt * acc));
                            vs[k][a] += dt * acc;
                        }
                    }
                    ps[k][a] += dt * vs[k][a];
                    match gm.angular_velocity[a] {
                        Some(w) => ws[k][a] = w,
                        None => {
                            let mut acc = t[a] * ii;
                            acc *= 1.0 - lambda * sign0(acc * (ws[k][a] + 0.5 * dt * acc));
                            ws[k][a] += dt * acc;
                        }
                    }
                }
                max_d2 = max_d2.max(norm2(sub(ps[k], pos_ref[idx])));
                k += 1;
            }
            max_d2
        })
        .reduce(|| 0.0, f64::max)
}
