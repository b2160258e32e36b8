//! Frictional contacts (paper Eq. 6): the candidate pairs of a Verlet list, each active or not.
//!
//! ```text
//! a candidate becomes active when it touches (pen ≥ 0): pen₀ = pen, Fs = 0   (zero force then)
//! ΔD = pen − pen₀ < 0       → inactive again (separated)
//! Fn = kn·ΔD;  Fs = rot(Fs) − ks·Δu_s,  |Fs| ≤ Fn·tanφ_c (scaled back onto the cap)
//! ```
//! A bond broken in shear becomes an active contact that keeps its pen₀ (Yade keeps the same
//! interaction, no longer cohesive), so in tension it separates at the next step.

use super::bonds::{Kinematics, PairForce, pair_force, pair_geom, stiffness, update_shear};
use super::math::{V3, add, norm2, scale, sub};
use super::params::LawConsts;

/// "No slot" in [`Pending`]'s per-particle table.
const NO_SLOT: u32 = u32::MAX;

/// A candidate pair of the contact list, frictional when active.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Contact {
    /// First particle.
    pub i: u32,
    /// Second particle (j > i).
    pub j: u32,
    /// Penetration at detection (or at bonding, for a broken bond) [m].
    pub pen0: f64,
    /// Normal stiffness kn [N/m] (set when activated).
    pub kn: f64,
    /// Shear force on j [N].
    pub shear: [f64; 3],
    /// Whether the pair is in contact.
    pub active: bool,
}

impl Contact {
    /// An inactive candidate.
    pub fn candidate(i: u32, j: u32) -> Self {
        Contact {
            i,
            j,
            pen0: 0.0,
            kn: 0.0,
            shear: [0.0; 3],
            active: false,
        }
    }
}

/// The frictional law for one candidate; returns the pair force (zero when inactive).
#[inline(always)]
pub fn contact_force(c: &mut Contact, k: &Kinematics, law: &LawConsts) -> PairForce {
    let (i, j) = (c.i as usize, c.j as usize);
    let g = pair_geom(k, i, j);
    if !c.active {
        if g.pen >= 0.0 {
            c.active = true;
            c.pen0 = g.pen;
            c.kn = stiffness(law, g.ri, g.rj);
            c.shear = [0.0; 3];
        }
        return PairForce::default();
    }
    let dd = g.pen - c.pen0;
    if dd < 0.0 {
        c.active = false;
        c.shear = [0.0; 3];
        return PairForce::default();
    }
    let fn_n = c.kn * dd;
    let mut s = update_shear(k, i, j, &g, c.shear, law.ks_over_kn * c.kn);
    let fs2 = norm2(s);
    let cap = fn_n * law.tan_contact;
    if fs2 > cap * cap {
        let fs = fs2.sqrt();
        s = scale(s, cap / fs);
    }
    c.shear = s;
    pair_force(&g, fn_n, s)
}

/// Contacts made by breaks since the last flush ([`crate::dem::Sim`], "Broken bonds"), with
/// the force and torque they exert on each particle they touch. They are evaluated serially in
/// list order, and each particle's share is added after its bonds and sorted contacts.
#[derive(Debug, Clone, Default)]
pub struct Pending {
    /// The contacts, in break order.
    pub contacts: Vec<Contact>,
    /// Per particle: its slot in `sums`, or `NO_SLOT` (4 B per particle).
    slot: Vec<u32>,
    /// The particles with a slot, in slot order.
    touched: Vec<u32>,
    /// Per slot: (force, torque) of the pending contacts on that particle [N, N·m].
    sums: Vec<[V3; 2]>,
}

impl Pending {
    /// No pending contact, for `n` particles.
    pub fn new(n: usize) -> Self {
        Pending {
            slot: vec![NO_SLOT; n],
            ..Pending::default()
        }
    }

    /// Add a contact (its pair must not be listed yet).
    pub fn push(&mut self, c: Contact) {
        for p in [c.i, c.j] {
            let s = &mut self.slot[p as usize];
            if *s == NO_SLOT {
                *s = self.touched.len() as u32;
                self.touched.push(p);
                self.sums.push([[0.0; 3]; 2]);
            }
        }
        self.contacts.push(c);
    }

    /// Run the contact law on every pending contact and sum its force and torque per particle.
    pub fn forces(&mut self, k: &Kinematics, law: &LawConsts) {
        for s in &mut self.sums {
            *s = [[0.0; 3]; 2];
        }
        for c in &mut self.contacts {
            let f = contact_force(c, k, law);
            let (i, j) = (c.i as usize, c.j as usize);
            let si = &mut self.sums[self.slot[i] as usize];
            *si = [add(si[0], f.f_i), add(si[1], f.torque(k.radius[i]))];
            let sj = &mut self.sums[self.slot[j] as usize];
            *sj = [sub(sj[0], f.f_i), add(sj[1], f.torque(k.radius[j]))];
        }
    }

    /// The pending contacts' (force, torque) on particle `k` of the last [`Pending::forces`],
    /// if any touches it.
    #[inline(always)]
    pub fn sum_of(&self, k: usize) -> Option<&[V3; 2]> {
        match self.slot[k] {
            NO_SLOT => None,
            s => Some(&self.sums[s as usize]),
        }
    }

    /// Empty the list, returning its contacts.
    pub fn take(&mut self) -> Vec<Contact> {
        for &p in &self.touched {
            self.slot[p as usize] = NO_SLOT;
        }
        self.touched.clear();
        self.sums.clear();
        std::mem::take(&mut self.contacts)
    }
}

/// Elastic energy of an active contact ½·kn·ΔD² + ½·|Fs|²/ks [J] (0 when inactive).
pub fn contact_energy(c: &Contact, k: &Kinematics, law: &LawConsts) -> f64 {
    if !c.active {
        return 0.0;
    }
    let g = pair_geom(k, c.i as usize, c.j as usize);
    let dd = g.pen - c.pen0;
    0.5 * c.kn * dd * dd + 0.5 * norm2(c.shear) / (law.ks_over_kn * c.kn)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::params::Material;

    #[test]
    fn friction_cap_is_fn_tan_phi_c() {
        let m = Material::default();
        let law = m.law();
        let r = 1e-3;
        let dt = 1e-8;
        let z = [[0.0; 3]; 2];
        let rad = [r, r];
        let mut c = Contact::candidate(0, 1);
        // detection at touching distance: zero force, pen0 = 0
        let pos0 = [[0.0; 3], [2.0 * r, 0.0, 0.0]];
        let k = Kinematics {
            pos: &pos0,
            vel: &z,
            ang_vel: &z,
            radius: &rad,
            dt,
        };
        assert_eq!(contact_force(&mut c, &k, &law), PairForce::default());
        assert!(c.active);
        // compress by δ and slide fast along y
        let delta = 1e-7;
        let pos = [[0.0; 3], [2.0 * r - delta, 0.0, 0.0]];
        let vel = [[0.0; 3], [0.0, 100.0, 0.0]];
        let k = Kinematics {
            pos: &pos,
            vel: &vel,
            ang_vel: &z,
            radius: &rad,
            dt,
        };
        let f = contact_force(&mut c, &k, &law);
        let fn_n = m.kn(r, r) * delta;
        assert!((f.f_i[0] + fn_n).abs() < 1e-9 * fn_n);
        assert!((crate::dem::math::norm(c.shear) - fn_n * law.tan_contact).abs() < 1e-9 * fn_n);
        assert!(c.shear[1] < 0.0, "friction opposes the slide of j");
        // separate: the contact goes inactive and exerts nothing
        let pos = [[0.0; 3], [2.0 * r + 1e-9, 0.0, 0.0]];
        let k = Kinematics {
            pos: &pos,
            vel: &z,
            ang_vel: &z,
            radius: &rad,
            dt,
        };
        assert_eq!(contact_force(&mut c, &k, &law), PairForce::default());
        assert!(!c.active);
    }
}
