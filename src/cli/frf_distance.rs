//! `swayid frf-distance`: the Mahalanobis distance of one FRF to a reference
//! group (`swayid_core::frf_stats`), per frequency on log gain and phase and
//! over the band; to stdout as one JSON document. Files are read as
//! `swayid compare-frfs` reads them.

use super::compare_frfs::{names, FrfFileArgs};
use super::flags::flagged;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use swayid_core::app::frf_stats::distance_to_reference;

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct FrfDistanceArgs {
    /// The FRF measured against the group.
    pub frf: PathBuf,
    /// The reference group's files (at least three), on the FRF's grid.
    #[arg(long, value_name = "FILE", num_args = 1.., required = true)]
    pub reference: Vec<PathBuf>,
    #[command(flatten)]
    pub files: FrfFileArgs,
}

pub fn run(args: FrfDistanceArgs) -> anyhow::Result<ExitCode> {
    swayid_core::frf_stats::check_reference_size(args.reference.len()).map_err(flagged)?;
    let frf_options = args.files.frf.options()?;
    let frf_path = std::slice::from_ref(&args.frf);
    let (frf, reference) = (
        args.files.load(frf_path)?,
        args.files.load(&args.reference)?,
    );
    let (frf_names, reference_names) = (names(frf_path), names(&args.reference));
    let distance = distance_to_reference(
        &frf.sources(&frf_names)[0],
        &reference.sources(&reference_names),
        &frf_options,
    )
    .map_err(flagged)?;
    super::output::write_json(&distance)?;
    Ok(ExitCode::SUCCESS)
}
