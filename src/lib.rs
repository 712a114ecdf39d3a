//! The `swayid` package's library: the two parts of the shell that do I/O
//! and that the integration tests start in-process: [`service`] (the HTTP
//! service) and [`store`] (persistence), with [`auth`] (access tokens)
//! shared by the service and `swayid token`. The science is in `swayid-core`;
//! the command line (`src/main.rs`, `src/cli/`) calls both.

pub mod auth;
pub mod service;
pub mod store;
