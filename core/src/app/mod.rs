//! The use cases both shells call: one recording analysed and fitted, FRF
//! points given directly fitted, group averages and the group-fit rule, a
//! simulation as callers ask for it, the published PRTS signal document and
//! the designed-stimulus documents (multisine, sum of sines, stepped sine),
//! the coordination of a stepped-sine trial, a study's per-file settings,
//! a joint fit over several conditions of one subject (`joint`), and two
//! sets of FRFs compared or one FRF's distance to a group (`frf_stats`). Each
//! composes the science modules and adds no science of its own.

pub mod analysis;
pub mod coordination;
pub mod frf_points;
pub mod frf_stats;
pub mod joint;
pub mod signal_document;
pub mod simulation;
pub mod stimulus;
pub mod study;
