//! Material and integration parameters (the paper's Table 1 as defaults).

use serde::{Deserialize, Serialize};

use super::error::{DemError, non_negative, positive};

/// The bonded-particle material: the paper's Table 1, one material for all particles.
///
/// Angles are given in degrees (config files) and converted by the `tan_*` methods.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Local equivalent Young's modulus E_eq [Pa]; kn = 2·E·Ra·Rb/(Ra + Rb). Default 15 GPa.
    pub young_modulus_pa: f64,
    /// Particle density ρ [kg/m³]. Default 2500.
    pub density_kg_m3: f64,
    /// Stiffness ratio ks/kn [-] (Yade's JCFpmMat `poisson`). Default 0.3.
    pub ks_over_kn: f64,
    /// Bond friction angle φ_b [deg]. Default 18.
    pub bond_friction_deg: f64,
    /// Contact (residual) friction angle φ_c [deg]. Default 18.
    pub contact_friction_deg: f64,
    /// Bond tensile strength t [Pa]; Fn,max = t·A_int. Default 4.5 MPa.
    pub tensile_strength_pa: f64,
    /// Bond cohesion c [Pa]; Fs,max = Fn·tanφ_b + c·A_int. Default 45 MPa.
    pub cohesion_pa: f64,
    /// Interaction range γ_int [-]: pairs with D ≤ γ_int·(Ra + Rb) are bonded at set-up. Default 1.3.
    pub interaction_range: f64,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            young_modulus_pa: 15e9,
            density_kg_m3: 2500.0,
            ks_over_kn: 0.3,
            bond_friction_deg: 18.0,
            contact_friction_deg: 18.0,
            tensile_strength_pa: 4.5e6,
            cohesion_pa: 45e6,
            interaction_range: 1.3,
        }
    }
}

impl Material {
    /// Check every field; the error names the field and its value.
    pub fn validate(&self) -> Result<(), DemError> {
        positive("material.young_modulus_pa", self.young_modulus_pa)?;
        positive("material.density_kg_m3", self.density_kg_m3)?;
        positive("material.ks_over_kn", self.ks_over_kn)?;
        non_negative("material.tensile_strength_pa", self.tensile_strength_pa)?;
        non_negative("material.cohesion_pa", self.cohesion_pa)?;
        for (f, v) in [
            ("material.bond_friction_deg", self.bond_friction_deg),
            ("material.contact_friction_deg", self.contact_friction_deg),
        ] {
            if !(v.is_finite() && (0.0..90.0).contains(&v)) {
                return Err(DemError::invalid(f, v, "must be in [0, 90) degrees"));
            }
        }
        if !(self.interaction_range.is_finite() && self.interaction_range >= 1.0) {
            return Err(DemError::invalid(
                "material.interaction_range",
                self.interaction_range,
                "must be >= 1",
            ));
        }
        Ok(())
    }

    /// tan φ_b [-].
    pub fn tan_bond_friction(&self) -> f64 {
        self.bond_friction_deg.to_radians().tan()
    }

    /// tan φ_c [-].
    pub fn tan_contact_friction(&self) -> f64 {
        self.contact_friction_deg.to_radians().tan()
    }

    /// Normal stiffness of a pair, kn = 2·E·Ra·Rb/(Ra + Rb) [N/m] (paper Eq. 2).
    #[inline(always)]
    pub fn kn(&self, ra: f64, rb: f64) -> f64 {
        2.0 * self.young_modulus_pa * ra * rb / (ra + rb)
    }

    /// Interaction area A_int = π·min(Ra, Rb)² [m²].
    #[inline(always)]
    pub fn area(ra: f64, rb: f64) -> f64 {
        let r = ra.min(rb);
        std::f64::consts::PI * r * r
    }

    /// P-wave speed of the particle material √(E/ρ) [m/s].
    pub fn wave_speed(&self) -> f64 {
        (self.young_modulus_pa / self.density_kg_m3).sqrt()
    }

    /// The constants the laws use in their hot loops.
    pub fn law(&self) -> LawConsts {
        LawConsts {
            ks_over_kn: self.ks_over_kn,
            tan_bond: self.tan_bond_friction(),
            tan_contact: self.tan_contact_friction(),
            tensile_pa: self.tensile_strength_pa,
            cohesion_pa: self.cohesion_pa,
            young_pa: self.young_modulus_pa,
        }
    }
}

/// Precomputed material constants used by the laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawConsts {
    /// ks/kn [-].
    pub ks_over_kn: f64,
    /// tan φ_b [-].
    pub tan_bond: f64,
    /// tan φ_c [-].
    pub tan_contact: f64,
    /// t [Pa].
    pub tensile_pa: f64,
    /// c [Pa].
    pub cohesion_pa: f64,
    /// E_eq [Pa].
    pub young_pa: f64,
}

/// Integration parameters (like Rapier's `IntegrationParameters`): `Copy`, `Default`, validated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimParams {
    /// Time step dt [s]. Default 1e-7 s; set it from [`crate::dem::setup::critical_time_step`] or
    /// the P-wave rule. [`crate::dem::Sim::new`] refuses dt above the critical step.
    pub dt_s: f64,
    /// Cundall local non-viscous damping λ [-], in [0, 1). Default 0.4.
    pub damping: f64,
    /// Gravity acceleration vector [m/s²]. Default (0, 0, 0).
    pub gravity_m_s2: [f64; 3],
    /// Verlet skin of the contact candidate list [m]; the list is rebuilt when a particle moved
    /// more than skin/2 since the last rebuild. Default 0 = 0.3 × mean radius, chosen at set-up.
    pub skin_m: f64,
    /// Check the state for NaN/infinity every this many steps [steps]. Default 100.
    pub finite_check_every: u64,
    /// Largest admissible dt as a fraction of the critical step √(m/k) [-]. Default 1.
    pub max_dt_fraction: f64,
    /// Store the particles along a Morton curve ([`crate::dem::order`]) for cache locality and
    /// two-thread scaling; crack events still name the input indices. Default true.
    pub spatial_order: bool,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            dt_s: 1e-7,
            damping: 0.4,
            gravity_m_s2: [0.0; 3],
            skin_m: 0.0,
            finite_check_every: 100,
            max_dt_fraction: 1.0,
            spatial_order: true,
        }
    }
}

impl SimParams {
    /// Check every field; the error names the field and its value.
    pub fn validate(&self) -> Result<(), DemError> {
        positive("dt_s", self.dt_s)?;
        if !(self.damping.is_finite() && (0.0..1.0).contains(&self.damping)) {
            return Err(DemError::invalid(
                "damping",
                self.damping,
                "must be in [0, 1)",
            ));
        }
        for (k, g) in self.gravity_m_s2.iter().enumerate() {
            if !g.is_finite() {
                return Err(DemError::invalid(
                    format!("gravity_m_s2[{k}]"),
                    g,
                    "must be finite",
                ));
            }
        }
        non_negative("skin_m", self.skin_m)?;
        if self.finite_check_every == 0 {
            return Err(DemError::invalid("finite_check_every", 0, "must be >= 1"));
        }
        positive("max_dt_fraction", self.max_dt_fraction)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_defaults_validate() {
        Material::default().validate().unwrap();
        SimParams::default().validate().unwrap();
    }

    #[test]
    fn bad_values_are_named() {
        let m = Material {
            young_modulus_pa: -1.0,
            ..Material::default()
        };
        let e = m.validate().unwrap_err().to_string();
        assert_eq!(e, "material.young_modulus_pa = -1 must be finite and > 0");
        let p = SimParams {
            damping: 1.5,
            ..SimParams::default()
        };
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "damping = 1.5 must be in [0, 1)"
        );
    }
}
