//! swayid-core's integration tests, as one binary.

mod dependencies;
mod frf_points;
mod fuzz_replay;
mod joint;
mod joint_bias;
mod model_families;
mod quality;
mod spectral;
