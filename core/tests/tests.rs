//! swayid-core's integration tests, as one binary.

mod dependencies;
mod fuzz_replay;
mod quality;
mod spectral;
