//! The `swayid` package's library: the two parts of the shell that do I/O
//! and that the integration tests start in-process: [`service`] (the HTTP
//! service) and [`store`] (persistence). The science is in `swayid-core`;
//! the command line (`src/main.rs`, `src/cli/`) calls both.

pub mod service;
pub mod store;
