//! Experiment drivers: they prepare groups and loading on a [`crate::dem::Sim`], step it, measure.

pub mod shear_box;
pub mod uniaxial;
