//! swayid-core: identification of human upright balance control from
//! support-surface tilt experiments, as a library.
//!
//! The science and the use cases both shells (the `swayid` command line and
//! HTTP service) call. It does no I/O: it takes numbers and text that the
//! shells have already read, and returns numbers. Its dependency tree holds
//! no HTTP, database, CLI or thread-pool crate (a test reads `cargo metadata`
//! to keep it so). Data flows one way:
//!
//! recording → cycles → spectra → FRF (→ group average) → fit → result
//!
//! [`app`] holds the use cases (shells → use cases → science); the other
//! modules are the science. See ARCHITECTURE.md for the code map.

pub mod anthropometrics;
pub mod app;
pub mod cancel;
pub mod coordination;
pub mod error;
pub mod export;
pub mod fit;
pub mod frf_points;
pub mod frf_stats;
pub mod group;
pub mod limits;
mod memo;
pub mod model;
#[cfg(feature = "plot")]
pub mod plot;
pub mod quality;
pub mod recording;
pub mod simulate;
pub mod spectral;
pub mod units;

pub use error::{ErrorKind, InputError};
