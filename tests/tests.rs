//! The `swayid` package's integration tests, as one binary so that the
//! service, the store and the CLI link once. Each module tests one surface;
//! `common` holds the helpers they share.

mod common;

mod browser;
mod cli_batch;
mod cli_coordination;
mod cli_fit;
mod cli_fit_frf;
mod cli_fit_joint;
mod cli_frf;
mod cli_markers;
mod cli_models;
mod cli_plot;
mod cli_prts;
mod cli_simulate;
mod cli_stimulus;
mod errors;
mod exports;
mod golden;
mod input_bounds;
mod readme;
mod round_trip;
mod sem_study;
mod serve_binary;
mod serve_instances;
mod service_api;
mod service_auth;
mod service_binary_uploads;
mod service_fits;
mod service_frf_stats;
mod service_frfs;
mod service_groups;
mod service_joint_fits;
mod service_limits;
mod service_load;
mod service_metrics;
mod service_recordings;
mod service_reliability;
mod service_stimuli;
mod store_durability;
mod store_group_commit;
mod store_sqlite;
mod store_suite;
mod store_tokens;
