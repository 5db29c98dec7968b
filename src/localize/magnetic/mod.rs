//! Localization by the magnetic field: the field map a filter reads
//! ([`field_grid`]) and the likelihood of a magnetometer reading under it.

pub mod field_grid;
