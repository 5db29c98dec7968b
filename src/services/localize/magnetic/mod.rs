//! Localization by the magnetic field: the field map a filter reads
//! ([`field_grid`]), the likelihood of a magnetometer reading under it
//! ([`likelihood`]), the magnetometer as a filter's sensor ([`sensor`]),
//! knowing when the filter is lost ([`lost`]) and the
//! `[localization.magnetic]` settings ([`params`]).

pub mod field_grid;
pub mod likelihood;
pub mod lost;
pub mod params;
pub mod sensor;

pub use params::MagneticParams;
