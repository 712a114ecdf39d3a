//! swayid-core's integration tests, as one binary.

mod bootstrap;
mod dependencies;
mod frf_points;
mod frf_stats;
mod fuzz_replay;
mod joint;
mod joint_bias;
mod model_families;
mod quality;
mod spectral;
mod stimuli;
