//! Helpers shared by the integration tests. Each test crate includes this
//! module (`mod common;`) and uses the parts it needs, so unused helpers are
//! expected in any one crate.
#![allow(dead_code)]

pub mod cli;
pub mod fixtures;
pub mod http;
pub mod postgres;
pub mod spec;
pub mod svg;
