//! The `swayid` package's integration tests, as one binary so that the
//! service, the store and the CLI link once. Each module tests one surface;
//! `common` holds the helpers they share.

mod common;

mod browser;
mod cli_batch;
mod cli_fit;
mod cli_fit_joint;
mod cli_frf;
mod cli_markers;
mod cli_plot;
mod cli_prts;
mod cli_simulate;
mod errors;
mod golden;
mod input_bounds;
mod round_trip;
mod sem_study;
mod serve_binary;
mod service_api;
mod service_fits;
mod service_groups;
mod service_joint_fits;
mod service_limits;
mod service_load;
mod service_recordings;
mod service_reliability;
mod store_durability;
mod store_joint_fits;
mod store_sqlite;
