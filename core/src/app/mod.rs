//! The use cases both shells call: one recording analysed and fitted, FRF
//! points given directly fitted, group averages and the group-fit rule, a
//! simulation as callers ask for it, the published PRTS signal document, and
//! a study's per-file settings. Each composes the science modules and adds
//! no science of its own.

pub mod analysis;
pub mod frf_points;
pub mod signal_document;
pub mod simulation;
pub mod study;
