//! swayid-core's integration tests, as one binary.

mod dependencies;
mod fuzz_replay;
mod joint;
mod quality;
mod spectral;
