//! The web pages `swayid serve` serves at `/`: server-rendered HTML (maud)
//! with plain forms, no script. Every page is drawn from the JSON API's own
//! responses: a handler sends the request the page stands for through the
//! service's router (`call`) and renders what comes back, so there is no
//! second implementation of anything. A problem+json answer is shown next to
//! the form field it names.
//!
//! Pages: `/` (upload, recordings, new group), `/ui/recordings/{id}` (FRF,
//! fit form, fits), `/ui/fits/{id}` (parameters, VAF, plots, downloads),
//! `/ui/groups/{id}` (averaged FRF with spread, group fit form, fits), and
//! with `--auth tokens` `/login` (the only open page: a token for a session
//! cookie) and `/logout`. Behind a login every form carries the session's
//! CSRF token and every submission is checked against it (`login.rs`).

mod login;
mod pages;

use super::auth::{Internal, WebSession, PAGE};
use super::AppState;
use axum::body::Body;
use axum::extract::{Form, Multipart, Path, State};
use axum::http::{header, Method, Request, StatusCode};
use axum::response::{IntoResponse, Redirect, Response};
use axum::routing::{get, post};
use axum::Extension;
use axum::Router;
use serde_json::{json, Map, Value};
use swayid_core::recording::RecordingFormat;
use tower::ServiceExt;

/// The pages' routes (merged beside the API's).
pub fn router() -> Router<AppState> {
    Router::new()
        .route("/", get(index))
        .route("/ui/recordings", post(upload))
        .route("/ui/recordings/{id}", get(recording))
        .route("/ui/recordings/{id}/fits", post(fit_recording))
        .route("/ui/fits/{id}", get(fit))
        .route("/ui/groups", post(create_group))
        .route("/ui/groups/{id}", get(group))
        .route("/ui/groups/{id}/fits", post(fit_group))
        .route("/ui/recordings/{id}/frf.csv", get(recording_frf_csv))
        .route("/ui/groups/{id}/frf.csv", get(group_frf_csv))
        .route("/ui/fits/{id}/parameters.csv", get(fit_parameters_csv))
        .route("/login", get(login::show).post(login::log_in))
        .route("/logout", post(login::log_out))
}

/// A page saying the session may not do this (403).
pub(crate) fn forbidden_page(detail: &str) -> maud::Markup {
    pages::problem("Not allowed", detail)
}

/// The session of a form submission when the pages are behind a login.
type Session = Option<Extension<WebSession>>;

/// 403 unless a form submitted behind a login carries its session's CSRF
/// token (the pages without a login have no session and no token).
fn csrf_refused(session: &Session, given: Option<&str>) -> Option<Response> {
    let Some(Extension(session)) = session else {
        return None;
    };
    if given.is_some_and(|given| session.csrf_matches(given)) {
        return None;
    }
    Some(page(
        StatusCode::FORBIDDEN,
        pages::problem(
            "Not allowed",
            "the form did not carry this session's CSRF token (was it sent from another site, or from a page older than your login?); reload the page and send it again",
        ),
    ))
}

/// The `csrf` field of a urlencoded form.
fn csrf_of(fields: &[(String, String)]) -> Option<&str> {
    fields
        .iter()
        .find(|(k, _)| k == "csrf")
        .map(|(_, v)| v.as_str())
}

/// A JSON API answer: status and body (a problem+json on errors).
pub(crate) struct Answer {
    pub status: StatusCode,
    pub body: Value,
}

impl Answer {
    fn ok(&self) -> bool {
        self.status.is_success()
    }

    /// (field, detail) of a problem+json answer.
    fn problem(&self) -> (String, String) {
        let field = self.body["field"].as_str().unwrap_or("").to_string();
        let detail = self.body["detail"]
            .as_str()
            .map_or_else(|| self.body.to_string(), str::to_string);
        (field, detail)
    }
}

/// Largest API answer a page reads, in bytes.
const MAX_ANSWER_BYTES: usize = 64 * 1024 * 1024;

/// A request to the service's own router, on behalf of the logged-in user,
/// if any (the API sees their token, and the Host check and metrics know it
/// for a page's own call).
fn api_request(method: Method, uri: &str) -> axum::http::request::Builder {
    let principal = PAGE.try_with(|page| page.principal.clone()).ok();
    Request::builder()
        .method(method)
        .uri(uri)
        .extension(Internal(principal))
}

/// Sends one request through the service's own router.
async fn call(
    state: &AppState,
    method: Method,
    uri: &str,
    media: Option<&str>,
    body: Vec<u8>,
) -> Answer {
    let mut request = api_request(method, uri);
    if let Some(media) = media {
        request = request.header(header::CONTENT_TYPE, media);
    }
    let Ok(request) = request.body(Body::from(body)) else {
        return internal(format!("{uri}: not a valid request"));
    };
    let Ok(response) = super::router(state.clone()).oneshot(request).await;
    let status = response.status();
    match axum::body::to_bytes(response.into_body(), MAX_ANSWER_BYTES).await {
        Ok(bytes) => Answer {
            status,
            body: serde_json::from_slice(&bytes).unwrap_or(Value::Null),
        },
        Err(e) => internal(format!("{uri}: reading the answer: {e}")),
    }
}

fn internal(detail: String) -> Answer {
    Answer {
        status: StatusCode::INTERNAL_SERVER_ERROR,
        body: json!({ "detail": detail }),
    }
}

async fn get_json(state: &AppState, uri: &str) -> Answer {
    call(state, Method::GET, uri, None, Vec::new()).await
}

fn page(status: StatusCode, markup: maud::Markup) -> Response {
    (status, markup).into_response()
}

/// What a form showed, to show it again with an error next to a field.
#[derive(Debug, Default, Clone)]
pub(crate) struct FormState {
    pub values: Map<String, Value>,
    pub error: Option<(String, String)>,
}

impl FormState {
    pub fn value(&self, name: &str) -> &str {
        self.values.get(name).and_then(|v| v.as_str()).unwrap_or("")
    }
}

async fn index(State(state): State<AppState>) -> Response {
    index_with(
        &state,
        StatusCode::OK,
        FormState::default(),
        FormState::default(),
    )
    .await
}

async fn index_with(
    state: &AppState,
    status: StatusCode,
    upload: FormState,
    group: FormState,
) -> Response {
    let list = get_json(state, "/v1/recordings?limit=500").await;
    page(status, pages::index(&list.body, &upload, &group))
}

/// Upload fields passed to `POST /v1/recordings` as query parameters (the
/// input options of CSV, MAT and C3D uploads).
const CSV_FIELDS: [&str; 12] = [
    "sample_rate_hz",
    "variable",
    "unit",
    "time_column",
    "stimulus_column",
    "response_column",
    "preset",
    "cycle_samples",
    "label",
    "condition",
    "mass_kg",
    "height_m",
];

async fn upload(
    State(state): State<AppState>,
    session: Session,
    mut multipart: Multipart,
) -> Response {
    let mut form = FormState::default();
    let mut file: Option<(String, Vec<u8>)> = None;
    loop {
        match multipart.next_field().await {
            Ok(Some(field)) => {
                let name = field.name().unwrap_or("").to_string();
                let file_name = field.file_name().map(str::to_string);
                match field.bytes().await {
                    Ok(bytes) if name == "file" => {
                        file = Some((file_name.unwrap_or_default(), bytes.to_vec()))
                    }
                    Ok(bytes) => {
                        let text = String::from_utf8_lossy(&bytes).trim().to_string();
                        form.values.insert(name, Value::String(text));
                    }
                    Err(e) => {
                        form.error =
                            Some(("file".into(), format!("the upload could not be read: {e}")));
                        return index_with(
                            &state,
                            StatusCode::BAD_REQUEST,
                            form,
                            FormState::default(),
                        )
                        .await;
                    }
                }
            }
            Ok(None) => break,
            Err(e) => {
                form.error = Some(("file".into(), format!("the upload could not be read: {e}")));
                return index_with(&state, StatusCode::BAD_REQUEST, form, FormState::default())
                    .await;
            }
        }
    }
    if let Some(refused) = csrf_refused(&session, form.values.get("csrf").and_then(Value::as_str)) {
        return refused;
    }
    let Some((file_name, bytes)) = file.filter(|(_, b)| !b.is_empty()) else {
        form.error = Some((
            "file".into(),
            "choose a recording file (CSV, JSON, MATLAB .mat or C3D)".into(),
        ));
        return index_with(
            &state,
            StatusCode::UNPROCESSABLE_ENTITY,
            form,
            FormState::default(),
        )
        .await;
    };
    // The format by extension and content, as the CLI tells it; the file goes
    // to the API with the media type of that format.
    let format = RecordingFormat::detect(&file_name, &bytes);
    let answer = if format == RecordingFormat::Json {
        match json_upload(&form, &bytes) {
            Ok(body) => {
                call(
                    &state,
                    Method::POST,
                    "/v1/recordings",
                    Some("application/json"),
                    body,
                )
                .await
            }
            Err(error) => {
                form.error = Some(error);
                return index_with(&state, StatusCode::BAD_REQUEST, form, FormState::default())
                    .await;
            }
        }
    } else {
        let query: Vec<(&str, &str)> = CSV_FIELDS
            .iter()
            .map(|f| (*f, form.value(f)))
            .filter(|(_, v)| !v.is_empty())
            .collect();
        let query = serde_urlencoded::to_string(query).unwrap_or_default();
        let media = match format {
            RecordingFormat::Mat => "application/x-matlab-data",
            RecordingFormat::C3d => "application/x-c3d",
            RecordingFormat::Npy => "application/x-npy",
            RecordingFormat::F64le => "application/octet-stream",
            RecordingFormat::Csv | RecordingFormat::Json => "text/csv",
        };
        call(
            &state,
            Method::POST,
            &format!("/v1/recordings?{query}"),
            Some(media),
            bytes,
        )
        .await
    };
    if answer.ok() {
        let id = answer.body["id"].as_str().unwrap_or("");
        return Redirect::to(&format!("/ui/recordings/{id}")).into_response();
    }
    form.error = Some(answer.problem());
    index_with(&state, answer.status, form, FormState::default()).await
}

/// A JSON recording with the form's label, condition and subject set on it.
fn json_upload(form: &FormState, bytes: &[u8]) -> Result<Vec<u8>, (String, String)> {
    let mut doc: Value = serde_json::from_slice(bytes)
        .map_err(|e| ("file".to_string(), format!("the file is not JSON: {e}")))?;
    let Some(object) = doc.as_object_mut() else {
        return Err(("file".into(), "a JSON recording is an object".into()));
    };
    for key in ["label", "condition"] {
        if !form.value(key).is_empty() {
            object.insert(key.into(), Value::String(form.value(key).into()));
        }
    }
    let (mass, height) = (form.value("mass_kg"), form.value("height_m"));
    if !mass.is_empty() || !height.is_empty() {
        let number = |name: &str, text: &str| {
            text.parse::<f64>().map_err(|_| {
                (
                    name.to_string(),
                    format!("{name}: {text:?} is not a number"),
                )
            })
        };
        object.insert(
            "subject".into(),
            json!({ "mass_kg": number("mass_kg", mass)?, "height_m": number("height_m", height)? }),
        );
    }
    serde_json::to_vec(&doc).map_err(|e| ("file".into(), e.to_string()))
}

async fn recording(State(state): State<AppState>, Path(id): Path<String>) -> Response {
    recording_with(&state, &id, StatusCode::OK, FormState::default()).await
}

async fn recording_with(
    state: &AppState,
    id: &str,
    status: StatusCode,
    form: FormState,
) -> Response {
    let stored = get_json(state, &format!("/v1/recordings/{id}")).await;
    if !stored.ok() {
        return page(
            stored.status,
            pages::problem("Recording", &stored.problem().1),
        );
    }
    let fits = get_json(state, &format!("/v1/recordings/{id}/fits")).await;
    let models = get_json(state, "/v1/models").await;
    page(
        status,
        pages::recording(id, &stored.body, &fits.body, &models.body, &form),
    )
}

/// A fit form's fields as a FitRequest (the JSON the API reads), or the
/// field that is not well formed.
fn fit_request(form: &FormState) -> Result<Value, (String, String)> {
    let mut request = Map::new();
    if !form.value("model").is_empty() {
        request.insert("model".into(), Value::String(form.value("model").into()));
    }
    let number = |name: &str, text: &str| -> Result<f64, (String, String)> {
        text.trim()
            .parse::<f64>()
            .map_err(|_| (name.to_string(), format!("{text:?} is not a number")))
    };
    // `ID=VALUE, …` and `ID=LOW..HIGH, …`.
    let pairs = |name: &str| -> Vec<(String, String)> {
        form.value(name)
            .split([',', ';', '\n'])
            .filter(|s| !s.trim().is_empty())
            .map(|s| match s.split_once('=') {
                Some((k, v)) => (k.trim().to_string(), v.trim().to_string()),
                None => (s.trim().to_string(), String::new()),
            })
            .collect()
    };
    let mut fixed = Map::new();
    for (id, value) in pairs("fixed") {
        fixed.insert(id, json!(number("fixed", &value)?));
    }
    if !fixed.is_empty() {
        request.insert("fixed".into(), Value::Object(fixed));
    }
    let mut bounds = Map::new();
    for (id, range) in pairs("bounds") {
        let Some((lo, hi)) = range.split_once("..") else {
            return Err((
                "bounds".into(),
                format!("{id}: write ID=LOW..HIGH, e.g. Kp=100..3000 (got {range:?})"),
            ));
        };
        bounds.insert(id, json!([number("bounds", lo)?, number("bounds", hi)?]));
    }
    if !bounds.is_empty() {
        request.insert("bounds".into(), Value::Object(bounds));
    }
    let (lo, hi) = (form.value("band_lo_hz"), form.value("band_hi_hz"));
    if !lo.is_empty() || !hi.is_empty() {
        let lo = if lo.is_empty() {
            0.05
        } else {
            number("band_hz", lo)?
        };
        let hi = if hi.is_empty() {
            2.05
        } else {
            number("band_hz", hi)?
        };
        request.insert("band_hz".into(), json!([lo, hi]));
    }
    let (mass, height) = (form.value("mass_kg"), form.value("height_m"));
    if !mass.is_empty() || !height.is_empty() {
        request.insert(
            "subject".into(),
            json!({ "mass_kg": number("mass_kg", mass)?, "height_m": number("height_m", height)? }),
        );
    }
    Ok(Value::Object(request))
}

fn form_state(fields: Vec<(String, String)>) -> FormState {
    FormState {
        values: fields
            .into_iter()
            .map(|(k, v)| (k, Value::String(v)))
            .collect(),
        error: None,
    }
}

/// Posts a fit form to `api` and opens the fit, or shows the form again.
async fn post_fit_form(
    state: &AppState,
    api: &str,
    fields: Vec<(String, String)>,
) -> Result<String, (StatusCode, FormState)> {
    let mut form = form_state(fields);
    let request = match fit_request(&form) {
        Ok(request) => request,
        Err(error) => {
            form.error = Some(error);
            return Err((StatusCode::BAD_REQUEST, form));
        }
    };
    let answer = call(
        state,
        Method::POST,
        api,
        Some("application/json"),
        request.to_string().into_bytes(),
    )
    .await;
    if answer.ok() {
        return Ok(format!(
            "/ui/fits/{}",
            answer.body["id"].as_str().unwrap_or("")
        ));
    }
    form.error = Some(answer.problem());
    Err((answer.status, form))
}

async fn fit_recording(
    State(state): State<AppState>,
    Path(id): Path<String>,
    session: Session,
    Form(fields): Form<Vec<(String, String)>>,
) -> Response {
    if let Some(refused) = csrf_refused(&session, csrf_of(&fields)) {
        return refused;
    }
    match post_fit_form(&state, &format!("/v1/recordings/{id}/fits"), fields).await {
        Ok(location) => Redirect::to(&location).into_response(),
        Err((status, form)) => recording_with(&state, &id, status, form).await,
    }
}

async fn fit(State(state): State<AppState>, Path(id): Path<String>) -> Response {
    let stored = get_json(&state, &format!("/v1/fits/{id}")).await;
    if !stored.ok() {
        return page(stored.status, pages::problem("Fit", &stored.problem().1));
    }
    page(StatusCode::OK, pages::fit(&id, &stored.body))
}

async fn create_group(
    State(state): State<AppState>,
    session: Session,
    Form(fields): Form<Vec<(String, String)>>,
) -> Response {
    if let Some(refused) = csrf_refused(&session, csrf_of(&fields)) {
        return refused;
    }
    let ids: Vec<&str> = fields
        .iter()
        .filter(|(k, _)| k == "recording_ids")
        .map(|(_, v)| v.as_str())
        .collect();
    let label = fields
        .iter()
        .find(|(k, _)| k == "label")
        .map_or("", |(_, v)| v.as_str());
    let answer = call(
        &state,
        Method::POST,
        "/v1/groups",
        Some("application/json"),
        json!({ "recording_ids": ids, "label": label })
            .to_string()
            .into_bytes(),
    )
    .await;
    if answer.ok() {
        let id = answer.body["id"].as_str().unwrap_or("");
        return Redirect::to(&format!("/ui/groups/{id}")).into_response();
    }
    let mut form = form_state(vec![("label".into(), label.to_string())]);
    form.error = Some(answer.problem());
    index_with(&state, answer.status, FormState::default(), form).await
}

async fn group(State(state): State<AppState>, Path(id): Path<String>) -> Response {
    group_with(&state, &id, StatusCode::OK, FormState::default()).await
}

async fn group_with(state: &AppState, id: &str, status: StatusCode, form: FormState) -> Response {
    let stored = get_json(state, &format!("/v1/groups/{id}")).await;
    if !stored.ok() {
        return page(stored.status, pages::problem("Group", &stored.problem().1));
    }
    let fits = get_json(state, &format!("/v1/groups/{id}/fits")).await;
    let models = get_json(state, "/v1/models").await;
    page(
        status,
        pages::group(id, &stored.body, &fits.body, &models.body, &form),
    )
}

async fn fit_group(
    State(state): State<AppState>,
    Path(id): Path<String>,
    session: Session,
    Form(fields): Form<Vec<(String, String)>>,
) -> Response {
    if let Some(refused) = csrf_refused(&session, csrf_of(&fields)) {
        return refused;
    }
    match post_fit_form(&state, &format!("/v1/groups/{id}/fits"), fields).await {
        Ok(location) => Redirect::to(&location).into_response(),
        Err((status, form)) => group_with(&state, &id, status, form).await,
    }
}

/// A download of the API's own CSV answer (`Accept: text/csv`: the tables
/// of `swayid_core::export`, as the command line writes them) as the file
/// `name`; a problem is shown as a page.
async fn csv_download(state: &AppState, uri: &str, what: &str, name: &str) -> Response {
    let request = api_request(Method::GET, uri)
        .header(header::ACCEPT, "text/csv")
        .body(Body::empty());
    let Ok(request) = request else {
        return page(
            StatusCode::INTERNAL_SERVER_ERROR,
            pages::problem(what, &format!("{uri}: not a valid request")),
        );
    };
    let Ok(response) = super::router(state.clone()).oneshot(request).await;
    let status = response.status();
    let bytes = match axum::body::to_bytes(response.into_body(), MAX_ANSWER_BYTES).await {
        Ok(bytes) => bytes,
        Err(e) => {
            let answer = internal(format!("{uri}: reading the answer: {e}"));
            return page(answer.status, pages::problem(what, &answer.problem().1));
        }
    };
    if !status.is_success() {
        let answer = Answer {
            status,
            body: serde_json::from_slice(&bytes).unwrap_or(Value::Null),
        };
        return page(status, pages::problem(what, &answer.problem().1));
    }
    (
        StatusCode::OK,
        [
            (header::CONTENT_TYPE, "text/csv; charset=utf-8".to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{name}\""),
            ),
        ],
        bytes,
    )
        .into_response()
}

async fn recording_frf_csv(State(state): State<AppState>, Path(id): Path<String>) -> Response {
    let uri = format!("/v1/recordings/{id}/frf");
    csv_download(&state, &uri, "FRF", "frf.csv").await
}

async fn group_frf_csv(State(state): State<AppState>, Path(id): Path<String>) -> Response {
    let uri = format!("/v1/groups/{id}");
    csv_download(&state, &uri, "FRF", "group_frf.csv").await
}

async fn fit_parameters_csv(State(state): State<AppState>, Path(id): Path<String>) -> Response {
    let uri = format!("/v1/fits/{id}");
    csv_download(&state, &uri, "Fit", "parameters.csv").await
}
