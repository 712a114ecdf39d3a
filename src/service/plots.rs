//! SVG plot endpoints (`image/svg+xml`), drawn by the science core's plot
//! module: `GET /v1/recordings/{id}/frf.svg` and `GET /v1/groups/{id}/frf.svg`
//! (Bode plot of the FRF), `GET /v1/fits/{id}/bode.svg` (with the stored
//! fit's model curve and parameter table) and `GET /v1/fits/{id}/timeseries.svg`
//! (cycle averages with the model's response). A fit is plotted from its
//! stored report, on the FRF it was fitted to (the recording's with the fit
//! request's FRF options, or the group's averaged FRF).

use super::error::ApiError;
use super::extract::{IdPath, QueryParams};
use super::fits::{stored_report, FitRequest};
use super::groups::load_group;
use super::recordings::FrfQuery;
use super::AppState;
use crate::store::{FitTarget, StoredFit};
use axum::extract::State;
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use swayid_core::fit::FitReport;
use swayid_core::plot::{bode_svg, timeseries_svg, PlotError};
use swayid_core::spectral::{frequency_response, CycleAverage, FrfPoint};

pub const SVG: &str = "image/svg+xml";

impl From<PlotError> for ApiError {
    fn from(error: PlotError) -> Self {
        match error {
            PlotError::NoPoints | PlotError::NoSamples { .. } => {
                ApiError::invalid(error.to_string()).with_field("f_max_hz")
            }
            other => ApiError::internal(other.to_string()),
        }
    }
}

fn svg_response(svg: String) -> Response {
    (
        StatusCode::OK,
        [(header::CONTENT_TYPE, HeaderValue::from_static(SVG))],
        svg,
    )
        .into_response()
}

pub async fn recording_frf_svg(
    State(state): State<AppState>,
    IdPath(id): IdPath,
    QueryParams(query): QueryParams<FrfQuery>,
) -> Result<Response, ApiError> {
    let options = query.options()?;
    let recording = state.recording(id.clone()).await?;
    state
        .heavy(move |_| {
            let frf = frequency_response(&recording, &options)?;
            let name = recording.label.as_deref().unwrap_or(&id);
            Ok(svg_response(bode_svg(
                &frf.frequencies,
                None,
                &format!("FRF of recording {name}"),
            )?))
        })
        .await
}

pub async fn group_frf_svg(
    State(state): State<AppState>,
    IdPath(id): IdPath,
) -> Result<Response, ApiError> {
    let group = load_group(&state, id).await?;
    state
        .heavy(move |_| {
            let title = format!(
                "Group {} (n = {})",
                group.stored.label,
                group.stored.recording_ids.len()
            );
            Ok(svg_response(bode_svg(
                &group.frf.mean_points(),
                None,
                &title,
            )?))
        })
        .await
}

/// What a stored fit was fitted to: the FRF points, the cycle averages the
/// VAF compared against, and a name for the title.
struct FittedData {
    points: Vec<FrfPoint>,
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
                    let frf = frequency_response(&recording, &options)?;
                    Ok(FittedData {
                        points: frf.frequencies,
                        cycle_average: frf.cycle_average,
                        name: format!("recording {}", recording.label.as_deref().unwrap_or(&id)),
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
                cycle_average: group.frf.cycle_average,
            })
        }
    }
}

/// A plot of a stored fit, drawn from its report and the FRF (or cycle
/// average) it was fitted to.
async fn fit_plot(
    state: &AppState,
    id: String,
    draw: fn(&FittedData, &FitReport) -> Result<String, ApiError>,
) -> Result<Response, ApiError> {
    let fit = state.store.get_fit(id).await?;
    let data = fitted_data(state, &fit).await?;
    state
        .heavy(move |_| {
            let report = stored_report(&fit)?;
            Ok(svg_response(draw(&data, &report)?))
        })
        .await
}

pub async fn fit_bode_svg(
    State(state): State<AppState>,
    IdPath(id): IdPath,
) -> Result<Response, ApiError> {
    fit_plot(&state, id, |data, report| {
        Ok(bode_svg(
            &data.points,
            Some(report),
            &format!("Fit of {}", data.name),
        )?)
    })
    .await
}

pub async fn fit_timeseries_svg(
    State(state): State<AppState>,
    IdPath(id): IdPath,
) -> Result<Response, ApiError> {
    fit_plot(&state, id, |data, report| {
        Ok(timeseries_svg(
            &data.cycle_average,
            Some(report),
            &format!("Cycle average of {}", data.name),
        )?)
    })
    .await
}
