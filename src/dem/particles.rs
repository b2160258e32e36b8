//! Particle state in struct-of-arrays form, and boundary groups with prescribed velocities.

use super::error::DemError;
use super::math::V3;

/// Spheres in struct-of-arrays form. Particles are never deleted; an index is a `u32`.
#[derive(Debug, Clone, PartialEq)]
pub struct Particles {
    /// Centre positions [m].
    pub pos: Vec<V3>,
    /// Velocities [m/s] (leapfrog: at the half step before the current time).
    pub vel: Vec<V3>,
    /// Angular velocities [rad/s] (at the half step).
    pub ang_vel: Vec<V3>,
    /// Contact forces of the last step (gravity excluded) [N].
    pub force: Vec<V3>,
    /// Contact torques of the last step [N·m].
    pub torque: Vec<V3>,
    /// Radii [m].
    pub radius: Vec<f64>,
    /// Inverse masses 1/m [1/kg], m = ρ·(4/3)·π·R³.
    pub inv_mass: Vec<f64>,
    /// Inverse moments of inertia 1/I [1/(kg·m²)], I = (2/5)·m·R².
    pub inv_inertia: Vec<f64>,
    /// Group index of each particle into [`crate::dem::Sim::groups`]; group 0 is free by convention.
    pub group: Vec<u16>,
}

impl Particles {
    /// Spheres at rest at `pos` [m] with radii `radius` [m] and density `density_kg_m3` [kg/m³],
    /// all in group 0. Checks lengths, finiteness and radii > 0.
    pub fn new(pos: Vec<V3>, radius: Vec<f64>, density_kg_m3: f64) -> Result<Self, DemError> {
        let n = pos.len();
        if radius.len() != n {
            return Err(DemError::LengthMismatch {
                field: "radius",
                got: radius.len(),
                expected: n,
            });
        }
        if n == 0 {
            return Err(DemError::EmptyPacking {
                origin: "particles".into(),
            });
        }
        if n > u32::MAX as usize / 2 {
            return Err(DemError::invalid("particles", n, "must be fewer than 2^31"));
        }
        for (k, (p, &r)) in pos.iter().zip(&radius).enumerate() {
            if !(r.is_finite() && r > 0.0) {
                return Err(DemError::invalid(
                    format!("radius of particle {k}"),
                    r,
                    "must be finite and > 0",
                ));
            }
            if !p.iter().all(|c| c.is_finite()) {
                return Err(DemError::invalid(
                    format!("position of particle {k}"),
                    format!("{p:?}"),
                    "must be finite",
                ));
            }
        }
        super::error::positive("density_kg_m3", density_kg_m3)?;
        let mass: Vec<f64> = radius
            .iter()
            .map(|r| density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .collect();
        Ok(Particles {
            vel: vec![[0.0; 3]; n],
            ang_vel: vec![[0.0; 3]; n],
            force: vec![[0.0; 3]; n],
            torque: vec![[0.0; 3]; n],
            inv_mass: mass.iter().map(|m| 1.0 / m).collect(),
            inv_inertia: mass
                .iter()
                .zip(&radius)
                .map(|(m, r)| 1.0 / (0.4 * m * r * r))
                .collect(),
            group: vec![0; n],
            pos,
            radius,
        })
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether there is no particle (never true for a constructed value).
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Mass of particle `k` [kg].
    pub fn mass(&self, k: usize) -> f64 {
        1.0 / self.inv_mass[k]
    }

    /// Kinetic energy, translational + rotational, from the stored velocities [J].
    pub fn kinetic_energy(&self) -> f64 {
        let mut e = 0.0;
        for k in 0..self.len() {
            e += 0.5 * super::math::norm2(self.vel[k]) / self.inv_mass[k];
            e += 0.5 * super::math::norm2(self.ang_vel[k]) / self.inv_inertia[k];
        }
        e
    }

    /// Total linear momentum Σ m·v [kg·m/s].
    pub fn momentum(&self) -> V3 {
        let mut p = [0.0; 3];
        for k in 0..self.len() {
            p = super::math::add(p, super::math::scale(self.vel[k], 1.0 / self.inv_mass[k]));
        }
        p
    }

    /// Smallest, mean and largest radius [m].
    pub fn radius_stats(&self) -> (f64, f64, f64) {
        let min = self.radius.iter().copied().fold(f64::INFINITY, f64::min);
        let max = self.radius.iter().copied().fold(0.0, f64::max);
        let mean = self.radius.iter().sum::<f64>() / self.len() as f64;
        (min, mean, max)
    }

    /// The same particles reordered: particle k of the result is particle `order[k]` of `self`
    /// (every field moves with it). Panics unless `order` is a permutation of 0..len.
    pub fn permuted(&self, order: &[u32]) -> Particles {
        assert_eq!(order.len(), self.len(), "a permutation of every particle");
        fn take<T: Copy>(v: &[T], order: &[u32]) -> Vec<T> {
            order.iter().map(|&k| v[k as usize]).collect()
        }
        let mut seen = vec![false; self.len()];
        for &k in order {
            assert!(!std::mem::replace(&mut seen[k as usize], true), "{k} twice");
        }
        Particles {
            pos: take(&self.pos, order),
            vel: take(&self.vel, order),
            ang_vel: take(&self.ang_vel, order),
            force: take(&self.force, order),
            torque: take(&self.torque, order),
            radius: take(&self.radius, order),
            inv_mass: take(&self.inv_mass, order),
            inv_inertia: take(&self.inv_inertia, order),
            group: take(&self.group, order),
        }
    }

    /// Bounding box of the sphere surfaces: (min corner, max corner) [m].
    pub fn surface_bounds(&self) -> (V3, V3) {
        surface_bounds(&self.pos, &self.radius)
    }
}

/// Bounding box of the surfaces of spheres at `pos` [m] with radii `radius` [m]:
/// (min corner, max corner) [m].
pub fn surface_bounds(pos: &[V3], radius: &[f64]) -> (V3, V3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (p, r) in pos.iter().zip(radius) {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a] - r);
            hi[a] = hi[a].max(p[a] + r);
        }
    }
    (lo, hi)
}

/// The motion imposed on a group of particles. `None` leaves a degree of freedom free (integrated
/// from forces); `Some(v)` prescribes its velocity, which the experiment driver may change between steps.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct GroupMotion {
    /// Prescribed velocity components (x, y, z) [m/s].
    pub velocity: [Option<f64>; 3],
    /// Prescribed angular velocity components (x, y, z) [rad/s].
    pub angular_velocity: [Option<f64>; 3],
}

impl GroupMotion {
    /// Every degree of freedom free.
    pub const FREE: GroupMotion = GroupMotion {
        velocity: [None; 3],
        angular_velocity: [None; 3],
    };

    /// All six degrees of freedom prescribed: velocity `v` [m/s], no rotation.
    pub fn driven(v: V3) -> Self {
        GroupMotion {
            velocity: [Some(v[0]), Some(v[1]), Some(v[2])],
            angular_velocity: [Some(0.0); 3],
        }
    }

    /// Only the z velocity prescribed to `vz` [m/s]; x, y and rotations free (the uniaxial ends).
    pub fn z_only(vz: f64) -> Self {
        GroupMotion {
            velocity: [None, None, Some(vz)],
            angular_velocity: [None; 3],
        }
    }
}
