//! The use cases both shells call: one recording analysed and fitted, group
//! averages and the group-fit rule, a simulation as callers ask for it, the
//! published PRTS signal document, a study's per-file settings, and a joint
//! fit over several conditions of one subject (`joint`). Each
//! composes the science modules and adds no science of its own.

pub mod analysis;
pub mod joint;
pub mod signal_document;
pub mod simulation;
pub mod study;
