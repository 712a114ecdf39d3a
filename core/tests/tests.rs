//! swayid-core's integration tests, as one binary.

mod dependencies;
mod quality;
mod spectral;
