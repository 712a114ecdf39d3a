//! `swayid plot`: one Bode figure of several results read from their JSON
//! files (`swayid frf --format json`, `swayid fit --format json`, `swayid
//! group`), overlaid with a legend, written as SVG, PNG or PDF.

use super::figure::FigureArgs;
use super::output::file_label;
use anyhow::{bail, Context};
use clap::Args;
use serde::Deserialize;
use std::path::PathBuf;
use std::process::ExitCode;
use swayid_core::fit::FitReport;
use swayid_core::plot::{
    bode_svg, warnings_of, Bode, BodeSeries, Figure, FrequencyRange, Spread, SpreadKind,
};
use swayid_core::spectral::FrfPoint;

/// Most files one figure overlays.
pub const MAX_FILES: usize = 12;

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// FRF, fit or group JSON files (at most 12), drawn in this order.
    #[arg(required = true, value_name = "FILE.json")]
    pub files: Vec<PathBuf>,
    /// The figure file; its extension (.svg, .png, .pdf) sets the format.
    #[arg(long, value_name = "FILE.svg|png|pdf")]
    pub out: PathBuf,
    /// Highest frequency shown, in Hz, or `all` (up to Nyquist). Default: the
    /// fit band when a fit is shown, else the default fit band (2.05 Hz).
    #[arg(long = "f-max", value_name = "HZ|all")]
    pub f_max: Option<String>,
    /// A group's between-subject spread: `sd` (±1 SD) or `ci95` (95 % CI of the mean).
    #[arg(long, default_value = "sd", value_parser = ["sd", "ci95"])]
    pub spread: String,
    /// Figure title (default: the file names).
    #[arg(long)]
    pub title: Option<String>,
    #[command(flatten)]
    pub figure: FigureArgs,
}

/// A group point as `swayid group` writes it: the mean and the SDs.
#[derive(Deserialize)]
struct GroupPoint {
    #[serde(flatten)]
    mean: FrfPoint,
    gain_sd: Option<f64>,
    phase_sd_deg: Option<f64>,
}

/// What one file holds.
enum Loaded {
    Frf(Vec<FrfPoint>),
    Fit(Box<FitReport>),
    Group {
        points: Vec<GroupPoint>,
        members: usize,
        fit: Option<Box<FitReport>>,
    },
}

fn parse_f_max(text: &str) -> anyhow::Result<FrequencyRange> {
    if text == "all" {
        return Ok(FrequencyRange::All);
    }
    match text.parse::<f64>() {
        Ok(f) if f > 0.0 && f.is_finite() => Ok(FrequencyRange::UpTo(f)),
        _ => bail!("--f-max: {text:?} is not allowed; a frequency in Hz above 0, or `all`"),
    }
}

fn load(path: &std::path::Path) -> anyhow::Result<(Loaded, Vec<String>)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let doc: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    let what = |e: serde_json::Error| anyhow::anyhow!("{}: {e}", path.display());
    let mut warnings = warnings_of(&doc);
    let loaded = if let Some(group) = doc.get("group") {
        warnings.extend(warnings_of(group));
        let members = group
            .get("members")
            .and_then(|m| m.as_array())
            .map_or(0, Vec::len);
        let points = serde_json::from_value(group.get("frequencies").cloned().unwrap_or_default())
            .map_err(what)?;
        let fit = match doc.get("fit") {
            Some(f) if !f.is_null() => {
                warnings.extend(warnings_of(f));
                Some(Box::new(serde_json::from_value(f.clone()).map_err(what)?))
            }
            _ => None,
        };
        Loaded::Group {
            points,
            members,
            fit,
        }
    } else if doc.get("parameters").is_some() {
        Loaded::Fit(Box::new(serde_json::from_value(doc).map_err(what)?))
    } else if let Some(frequencies) = doc.get("frequencies") {
        Loaded::Frf(serde_json::from_value(frequencies.clone()).map_err(what)?)
    } else {
        bail!("{}: neither an FRF (`frequencies`), a fit (`parameters`) nor a group (`group`) document", path.display());
    };
    Ok((loaded, warnings))
}

pub fn run(args: PlotArgs) -> anyhow::Result<ExitCode> {
    if args.files.len() > MAX_FILES {
        bail!(
            "FILE: {} files given; at most {MAX_FILES} can be overlaid in one figure",
            args.files.len()
        );
    }
    args.figure.check(&args.out, "--out")?;
    let figure = args.figure.figure(Figure::BODE)?;
    let range = match &args.f_max {
        Some(text) => parse_f_max(text)?,
        None => FrequencyRange::Default,
    };
    let kind = SpreadKind::parse(&args.spread).unwrap_or(SpreadKind::Sd);
    let loaded: Vec<(String, Loaded, Vec<String>)> = args
        .files
        .iter()
        .map(|p| load(p).map(|(l, w)| (file_label(p), l, w)))
        .collect::<anyhow::Result<_>>()?;
    let series: Vec<BodeSeries> = loaded
        .iter()
        .map(|(label, loaded, warnings)| {
            let series = match loaded {
                Loaded::Frf(points) => BodeSeries::frf(label.clone(), points.clone()),
                Loaded::Fit(fit) => BodeSeries::frf(label.clone(), Vec::new()).with_fit(fit),
                Loaded::Group {
                    points,
                    members,
                    fit,
                } => {
                    let mut s = BodeSeries::frf(
                        label.clone(),
                        points.iter().map(|p| p.mean.clone()).collect(),
                    );
                    s.spread = (*members > 1).then(|| Spread {
                        kind,
                        members: *members,
                        gain_sd: points.iter().map(|p| p.gain_sd).collect(),
                        phase_sd_deg: points.iter().map(|p| p.phase_sd_deg).collect(),
                    });
                    match fit {
                        Some(fit) => s.with_fit(fit),
                        None => s,
                    }
                }
            };
            series.with_warnings(warnings.clone())
        })
        .collect();
    let title = args.title.clone().unwrap_or_else(|| {
        loaded
            .iter()
            .map(|(l, _, _)| l.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    });
    let bode = Bode {
        range,
        figure,
        ..Bode::new(title, series)
    };
    args.figure.write(&args.out, &bode_svg(&bode)?, "--out")?;
    Ok(ExitCode::SUCCESS)
}
