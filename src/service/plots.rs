//! Figure endpoints, each in SVG, PNG and PDF (`.svg`, `.png`, `.pdf`),
//! drawn by the science core's plot module: `GET /v1/recordings/{id}/frf.*`
//! and `GET /v1/groups/{id}/frf.*` (Bode plot of the FRF; a group's with its
//! members' spread as a band), `GET /v1/fits/{id}/bode.*` (with the stored
//! fit's model curve and parameters), `GET /v1/fits/{id}/timeseries.*`
//! (cycle averages with the model's response), and `GET /v1/plots/bode.*`
//! (several recordings, groups and fits overlaid), `POST
//! /v1/plots/coordination.*` (a posted stepped-sine trial's relative phase
//! against step frequency, the body of `POST /v1/coordination`). A fit is plotted from its
//! stored report, on the FRF it was fitted to (the recording's with the fit
//! request's FRF options, or the group's averaged FRF). Every figure takes
//! `size`, `font_size` (pt) and `dpi` (PNG) in the query.

use super::error::ApiError;
use super::extract::{content_type, parse_json, IdPath, QueryParams, RawBody, JSON};
use super::fits::{stored_report, FitRequest};
use super::groups::load_group;
use super::recordings::FrfQuery;
use super::{endpoint, AppState, Handler, Route};
use crate::store::{FitTarget, StoredFit};
use axum::extract::State;
use axum::http::{header, HeaderMap, HeaderValue, Method, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use swayid_core::app::coordination::CoordinationRequest;
use swayid_core::fit::FitReport;
use swayid_core::plot::{
    bode_svg, coordination_svg, render, timeseries_svg, Bode, BodeSeries, Figure, Format,
    FrequencyRange, PlotError, SpreadKind,
};
use swayid_core::spectral::{CycleAverage, FrfPoint};

/// Most ids one overlay figure takes, over `fits`, `groups` and `recordings`.
pub const MAX_OVERLAY: usize = 12;

impl From<PlotError> for ApiError {
    fn from(error: PlotError) -> Self {
        if error.is_input() {
            ApiError::invalid(error.to_string()).with_field(error.field())
        } else {
            ApiError::internal(error.to_string())
        }
    }
}

/// The figure options every plot endpoint reads from the query.
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigureQuery {
    /// `WxH` in px, or with mm, cm or in.
    pub size: Option<String>,
    /// Text size in pt.
    pub font_size: Option<f64>,
    /// PNG resolution (dots per inch).
    pub dpi: Option<f64>,
    /// Highest frequency shown in Hz, or `all`.
    pub f_max: Option<String>,
    /// A group's spread: `sd` or `ci95`.
    pub spread: Option<String>,
    // The FRF options, for a recording's FRF.
    pub binning: Option<String>,
    pub points_per_decade: Option<f64>,
    pub f_max_hz: Option<f64>,
    pub detrend: Option<String>,
    // The overlay's members, comma-separated ids.
    pub fits: Option<String>,
    pub groups: Option<String>,
    pub recordings: Option<String>,
}

/// Default PNG resolution: one pixel per px.
const DEFAULT_DPI: f64 = 96.0;

impl FigureQuery {
    fn figure(&self, base: Figure) -> Result<Figure, ApiError> {
        let mut figure = base;
        if let Some(size) = &self.size {
            figure = figure.with_size(size)?;
        }
        if let Some(pt) = self.font_size {
            figure = figure.with_font_pt(pt)?;
        }
        Ok(figure)
    }

    fn range(&self, fallback: FrequencyRange) -> Result<FrequencyRange, ApiError> {
        match self.f_max.as_deref() {
            None => Ok(fallback),
            Some("all") => Ok(FrequencyRange::All),
            Some(text) => match text.parse::<f64>() {
                Ok(f) if f > 0.0 && f.is_finite() => Ok(FrequencyRange::UpTo(f)),
                _ => Err(ApiError::invalid(format!(
                    "f_max: {text:?} is not allowed; a frequency in Hz above 0, or \"all\""
                ))
                .with_field("f_max")),
            },
        }
    }

    fn spread(&self) -> Result<SpreadKind, ApiError> {
        match self.spread.as_deref() {
            None => Ok(SpreadKind::Sd),
            Some(text) => SpreadKind::parse(text).ok_or_else(|| {
                ApiError::invalid(format!("spread: {text:?} is not allowed; sd or ci95"))
                    .with_field("spread")
            }),
        }
    }

    fn frf(&self) -> FrfQuery {
        FrfQuery {
            binning: self.binning.clone(),
            points_per_decade: self.points_per_decade,
            f_max_hz: self.f_max_hz,
            detrend: self.detrend.clone(),
        }
    }

    /// Checks the dpi before any work.
    fn dpi(&self) -> Result<f64, ApiError> {
        let dpi = self.dpi.unwrap_or(DEFAULT_DPI);
        render("", Format::Svg, dpi)?;
        Ok(dpi)
    }
}

const SVG: u8 = 0;
const PNG: u8 = 1;
const PDF: u8 = 2;

fn format_of(code: u8) -> Format {
    match code {
        PNG => Format::Png,
        PDF => Format::Pdf,
        _ => Format::Svg,
    }
}

/// The figure as the response body in `format`.
pub fn figure_response(svg: &str, format: Format, dpi: f64) -> Result<Response, ApiError> {
    let body = render(svg, format, dpi)?;
    Ok((
        StatusCode::OK,
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static(format.media_type()),
        )],
        body,
    )
        .into_response())
}

/// The plot routes, in every format.
pub(super) fn routes() -> Vec<(Route, Handler)> {
    vec![
        endpoint(
            Method::GET,
            "/v1/recordings/{id}/frf.svg",
            recording_frf::<SVG>,
        ),
        endpoint(
            Method::GET,
            "/v1/recordings/{id}/frf.png",
            recording_frf::<PNG>,
        ),
        endpoint(
            Method::GET,
            "/v1/recordings/{id}/frf.pdf",
            recording_frf::<PDF>,
        ),
        endpoint(Method::GET, "/v1/groups/{id}/frf.svg", group_frf::<SVG>),
        endpoint(Method::GET, "/v1/groups/{id}/frf.png", group_frf::<PNG>),
        endpoint(Method::GET, "/v1/groups/{id}/frf.pdf", group_frf::<PDF>),
        endpoint(Method::GET, "/v1/fits/{id}/bode.svg", fit_bode::<SVG>),
        endpoint(Method::GET, "/v1/fits/{id}/bode.png", fit_bode::<PNG>),
        endpoint(Method::GET, "/v1/fits/{id}/bode.pdf", fit_bode::<PDF>),
        endpoint(
            Method::GET,
            "/v1/fits/{id}/timeseries.svg",
            fit_timeseries::<SVG>,
        ),
        endpoint(
            Method::GET,
            "/v1/fits/{id}/timeseries.png",
            fit_timeseries::<PNG>,
        ),
        endpoint(
            Method::GET,
            "/v1/fits/{id}/timeseries.pdf",
            fit_timeseries::<PDF>,
        ),
        endpoint(Method::GET, "/v1/plots/bode.svg", overlay::<SVG>),
        endpoint(Method::GET, "/v1/plots/bode.png", overlay::<PNG>),
        endpoint(Method::GET, "/v1/plots/bode.pdf", overlay::<PDF>),
        endpoint(
            Method::POST,
            "/v1/plots/coordination.svg",
            coordination::<SVG>,
        ),
        endpoint(
            Method::POST,
            "/v1/plots/coordination.png",
            coordination::<PNG>,
        ),
        endpoint(
            Method::POST,
            "/v1/plots/coordination.pdf",
            coordination::<PDF>,
        ),
    ]
}

/// The relative phase ankle − hip of a posted trial against step frequency,
/// with ± circular SD bars and the ±90° mode boundaries: the figure of
/// `swayid coordination --plot`, for the body `POST /v1/coordination` takes.
async fn coordination<const F: u8>(
    State(state): State<AppState>,
    headers: HeaderMap,
    QueryParams(query): QueryParams<FigureQuery>,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    content_type(&headers, &[JSON])?;
    let figure = query.figure(Figure::TIMESERIES)?;
    let dpi = query.dpi()?;
    state
        .heavy(move |_| {
            let request: CoordinationRequest = parse_json(&bytes)?;
            let document = request.run()?;
            let svg = coordination_svg(&document.steps, "Relative phase ankle − hip", figure)?;
            figure_response(&svg, format_of(F), dpi)
        })
        .await
}

/// A recording's FRF points and name.
async fn recording_series(
    state: &AppState,
    id: String,
    frf: &FrfQuery,
) -> Result<(Vec<FrfPoint>, String), ApiError> {
    let options = frf.options()?;
    let recording = state.recording(id.clone()).await?;
    state
        .heavy(move |_| {
            let frf = recording.frf(&options)?;
            let name = recording.valid.recording().label.clone().unwrap_or(id);
            Ok((frf.frequencies.clone(), name))
        })
        .await
}

async fn recording_frf<const F: u8>(
    State(state): State<AppState>,
    IdPath(id): IdPath,
    QueryParams(query): QueryParams<FigureQuery>,
) -> Result<Response, ApiError> {
    let figure = query.figure(Figure::BODE)?;
    let dpi = query.dpi()?;
    let frf = query.frf();
    let range = query.range(
        frf.f_max_hz
            .map_or(FrequencyRange::Default, FrequencyRange::UpTo),
    )?;
    let (points, name) = recording_series(&state, id, &frf).await?;
    state
        .heavy(move |_| {
            let bode = Bode {
                range,
                figure,
                ..Bode::new(
                    format!("FRF of recording {name}"),
                    vec![BodeSeries::frf("measured", points)],
                )
            };
            figure_response(&bode_svg(&bode)?, format_of(F), dpi)
        })
        .await
}

async fn group_frf<const F: u8>(
    State(state): State<AppState>,
    IdPath(id): IdPath,
    QueryParams(query): QueryParams<FigureQuery>,
) -> Result<Response, ApiError> {
    let figure = query.figure(Figure::BODE)?;
    let dpi = query.dpi()?;
    let range = query.range(FrequencyRange::Default)?;
    let spread = query.spread()?;
    let group = load_group(&state, id).await?;
    state
        .heavy(move |_| {
            let title = format!(
                "Group {} (n = {})",
                group.stored.label,
                group.stored.recording_ids.len()
            );
            let bode = Bode {
                range,
                figure,
                ..Bode::new(
                    title,
                    vec![BodeSeries::group("group mean", &group.frf, spread)],
                )
            };
            figure_response(&bode_svg(&bode)?, format_of(F), dpi)
        })
        .await
}

/// What a stored fit was fitted to: the FRF points (a group's with its
/// spread), the cycle averages the VAF compared against, and a name.
struct FittedData {
    points: Vec<FrfPoint>,
    group: Option<swayid_core::group::GroupFrf>,
    cycle_average: CycleAverage,
    name: String,
}

async fn fitted_data(state: &AppState, fit: &StoredFit) -> Result<FittedData, ApiError> {
    match &fit.target {
        FitTarget::Recording(id) => {
            let recording = state.recording(id.clone()).await?;
            let request = fit.request.clone();
            let id = id.clone();
            state
                .heavy(move |_| {
                    let options = FitRequest::parse(request.as_bytes())?.frf.options()?;
                    let frf = recording.frf(&options)?;
                    let label = recording.valid.recording().label.as_deref();
                    Ok(FittedData {
                        points: frf.frequencies.clone(),
                        group: None,
                        cycle_average: frf.cycle_average.clone(),
                        name: format!("recording {}", label.unwrap_or(&id)),
                    })
                })
                .await
        }
        FitTarget::Group(id) => {
            let group = load_group(state, id.clone()).await?;
            Ok(FittedData {
                points: group.frf.mean_points(),
                name: format!(
                    "group {} (n = {})",
                    group.stored.label,
                    group.stored.recording_ids.len()
                ),
                cycle_average: group.frf.cycle_average.clone(),
                group: Some(group.frf),
            })
        }
        FitTarget::Frf(id) => {
            let stored = state.store.get_frf(id.clone()).await?;
            let points = super::frfs::stored_points(&stored)?;
            Ok(FittedData {
                points: points.spectral_points(),
                group: None,
                cycle_average: CycleAverage::default(),
                name: format!("FRF points {}", points.label.as_deref().unwrap_or(id)),
            })
        }
    }
}

/// The series of a stored fit on its data; the warnings its stored report carries.
fn fit_series<'a>(
    data: &FittedData,
    report: &'a FitReport,
    stored: &StoredFit,
    label: &str,
    spread: SpreadKind,
) -> BodeSeries<'a> {
    let series = match &data.group {
        Some(group) => BodeSeries::group(label, group, spread),
        None => BodeSeries::frf(label, data.points.clone()),
    };
    let warnings = serde_json::from_str(&stored.report)
        .map(|doc| swayid_core::plot::warnings_of(&doc))
        .unwrap_or_default();
    series.with_fit(report).with_warnings(warnings)
}

async fn fit_bode<const F: u8>(
    State(state): State<AppState>,
    IdPath(id): IdPath,
    QueryParams(query): QueryParams<FigureQuery>,
) -> Result<Response, ApiError> {
    let figure = query.figure(Figure::BODE)?;
    let dpi = query.dpi()?;
    let range = query.range(FrequencyRange::Default)?;
    let spread = query.spread()?;
    let fit = state.store.get_fit(id).await?;
    let data = fitted_data(&state, &fit).await?;
    state
        .heavy(move |_| {
            let report = stored_report(&fit)?;
            let label = if data.group.is_some() {
                "group mean"
            } else {
                "measured"
            };
            let bode = Bode {
                range,
                figure,
                ..Bode::new(
                    format!("Fit of {}", data.name),
                    vec![fit_series(&data, &report, &fit, label, spread)],
                )
            };
            figure_response(&bode_svg(&bode)?, format_of(F), dpi)
        })
        .await
}

async fn fit_timeseries<const F: u8>(
    State(state): State<AppState>,
    IdPath(id): IdPath,
    QueryParams(query): QueryParams<FigureQuery>,
) -> Result<Response, ApiError> {
    let figure = query.figure(Figure::TIMESERIES)?;
    let dpi = query.dpi()?;
    let fit = state.store.get_fit(id).await?;
    if let FitTarget::Frf(frf_id) = &fit.target {
        return Err(ApiError::not_found(format!(
            "fit {:?} was fitted to FRF points ({frf_id:?}): there are no time series to plot",
            fit.id
        ))
        .with_field("id"));
    }
    let data = fitted_data(&state, &fit).await?;
    state
        .heavy(move |_| {
            let report = stored_report(&fit)?;
            let svg = timeseries_svg(
                &data.cycle_average,
                Some(&report),
                &format!("Cycle average of {}", data.name),
                figure,
            )?;
            figure_response(&svg, format_of(F), dpi)
        })
        .await
}

/// Comma-separated ids of one overlay parameter.
fn ids(list: &Option<String>) -> Vec<String> {
    list.iter()
        .flat_map(|l| l.split(','))
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect()
}

/// One Bode figure of several recordings, groups and fits, with a legend.
async fn overlay<const F: u8>(
    State(state): State<AppState>,
    QueryParams(query): QueryParams<FigureQuery>,
) -> Result<Response, ApiError> {
    let figure = query.figure(Figure::BODE)?;
    let dpi = query.dpi()?;
    let range = query.range(FrequencyRange::Default)?;
    let spread = query.spread()?;
    let (fit_ids, group_ids, recording_ids) =
        (ids(&query.fits), ids(&query.groups), ids(&query.recordings));
    let total = fit_ids.len() + group_ids.len() + recording_ids.len();
    if total == 0 || total > MAX_OVERLAY {
        return Err(ApiError::invalid(format!(
            "fits: {total} ids given over fits, groups and recordings; between 1 and {MAX_OVERLAY} are allowed (comma-separated)"
        ))
        .with_field("fits"));
    }
    let frf = query.frf();
    let mut recordings = Vec::new();
    for id in recording_ids {
        recordings.push(recording_series(&state, id, &frf).await?);
    }
    let mut groups = Vec::new();
    for id in group_ids {
        let group = load_group(&state, id).await?;
        groups.push((group.stored.label.clone(), group.frf));
    }
    let mut fits = Vec::new();
    for id in fit_ids {
        let fit = state.store.get_fit(id).await?;
        let data = fitted_data(&state, &fit).await?;
        fits.push((fit, data));
    }
    state
        .heavy(move |_| {
            let reports: Vec<FitReport> = fits
                .iter()
                .map(|(f, _)| stored_report(f))
                .collect::<Result<_, _>>()?;
            let mut series: Vec<BodeSeries> = Vec::new();
            for (points, name) in recordings {
                series.push(BodeSeries::frf(name, points));
            }
            for (label, group) in &groups {
                series.push(BodeSeries::group(label.clone(), group, spread));
            }
            for ((fit, data), report) in fits.iter().zip(&reports) {
                series.push(fit_series(
                    data,
                    report,
                    fit,
                    &format!("fit of {}", data.name),
                    spread,
                ));
            }
            let bode = Bode {
                range,
                figure,
                ..Bode::new("Bode plot", series)
            };
            figure_response(&bode_svg(&bode)?, format_of(F), dpi)
        })
        .await
}
