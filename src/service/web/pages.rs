//! The HTML of the web pages (maud), drawn from JSON API answers. Numbers are
//! shown at the precision of their SEM and carry their full value in
//! `data-value`; every input has a label; errors sit next to their field.

use super::FormState;
use crate::service::auth::PAGE;
use maud::{html, Markup, PreEscaped, DOCTYPE};
use serde_json::Value;
use swayid_core::plot::{significant, warnings_of, with_sem};

const STYLE: &str = "body{font-family:'DejaVu Sans',sans-serif;margin:1.5rem auto;max-width:72rem;padding:0 1rem;color:#111}
h1{font-size:1.5rem}h2{font-size:1.2rem;margin-top:2rem}
table{border-collapse:collapse}td,th{border-bottom:1px solid #ccc;padding:.3rem .6rem;text-align:left}
fieldset{border:1px solid #bbb;margin:.6rem 0;padding:.6rem}
label{display:inline-block;min-width:11rem}.row{margin:.35rem 0}
.error{color:#a40000;font-weight:bold;margin:.2rem 0}.warning{color:#8a4500}
img.figure{max-width:100%;border:1px solid #ddd}
a:focus,button:focus,input:focus,select:focus{outline:3px solid #1F77B4;outline-offset:2px}
button{padding:.35rem 1rem;font-size:1rem}nav a{margin-right:1rem}form.logout{display:inline;float:right}";

fn layout(title: &str, body: Markup) -> Markup {
    html! {
        (DOCTYPE)
        html lang="en" {
            head {
                meta charset="utf-8";
                meta name="viewport" content="width=device-width, initial-scale=1";
                title { (title) " · swayid" }
                style { (PreEscaped(STYLE)) }
            }
            body {
                nav {
                    a href="/" { "Recordings" } a href="/openapi.yaml" { "API" }
                    @if let Ok(page) = PAGE.try_with(Clone::clone) {
                        form.logout method="post" action="/logout" aria-label="Log out" {
                            (csrf_input())
                            span { "Token " (page.principal.token_id) " (" (page.principal.scope) ") " }
                            button type="submit" { "Log out" }
                        }
                    }
                }
                main { h1 { (title) } (body) }
            }
        }
    }
}

/// The hidden CSRF field every form carries when the pages are behind a
/// login (empty otherwise).
fn csrf_input() -> Markup {
    match PAGE.try_with(|page| page.csrf.clone()) {
        Ok(csrf) => html! { input type="hidden" name="csrf" value=(csrf); },
        Err(_) => html! {},
    }
}

/// The login page: the one page open when the server needs tokens.
pub fn login(error: Option<&str>, csrf: &str) -> Markup {
    layout(
        "Log in",
        html! {
            p { "This server needs an access token (made with " code { "swayid token create" } ")." }
            form method="post" action="/login" aria-label="Log in" {
                input type="hidden" name="csrf" value=(csrf);
                div.row {
                    label for="f-token" { "Access token" }
                    input id="f-token" name="token" type="password" autocomplete="off"
                        aria-invalid=(if error.is_some() { "true" } else { "false" })
                        aria-describedby="f-token-error";
                    @if let Some(error) = error {
                        p.error id="f-token-error" role="alert" data-field="token" { (error) }
                    }
                }
                button type="submit" { "Log in" }
            }
        },
    )
}

pub fn problem(what: &str, detail: &str) -> Markup {
    layout(
        what,
        html! { p.error role="alert" { (detail) } p { a href="/" { "Back to the recordings" } } },
    )
}

/// Whether the API's error `field` belongs to one of `names` (a path such
/// as `fixed.Kp` belongs to `fixed`).
fn names_field(field: &str, names: &[&str]) -> bool {
    let head = field.split(['.', '[', '/']).next().unwrap_or(field);
    names.contains(&head) || names.contains(&field)
}

/// The error shown under the input(s) `names`, if the form's error is theirs.
fn field_error(form: &FormState, id: &str, names: &[&str]) -> Markup {
    match &form.error {
        Some((field, detail)) if names_field(field, names) => html! {
            p.error id=(format!("{id}-error")) role="alert" data-field=(field) { (detail) }
        },
        _ => html! {},
    }
}

/// The form's error when no input of it is named (shown at its top).
fn form_error(form: &FormState, known: &[&str]) -> Markup {
    match &form.error {
        Some((field, detail)) if !names_field(field, known) => html! {
            p.error role="alert" data-field=(field) { (with_field(field, detail)) }
        },
        _ => html! {},
    }
}

/// A problem's detail with the field it names in front, once: the API's
/// details mostly begin with their field already (`variable: …`).
fn with_field(field: &str, detail: &str) -> String {
    let named = detail
        .strip_prefix(field)
        .is_some_and(|rest| rest.starts_with(':'));
    if field.is_empty() || named {
        detail.to_string()
    } else {
        format!("{field}: {detail}")
    }
}

fn input(form: &FormState, name: &str, label: &str, hint: &str, errors: &[&str]) -> Markup {
    input_with_id(form, &format!("f-{name}"), name, label, hint, errors)
}

fn input_with_id(
    form: &FormState,
    id: &str,
    name: &str,
    label: &str,
    hint: &str,
    errors: &[&str],
) -> Markup {
    let id = id.to_string();
    let invalid = form
        .error
        .as_ref()
        .is_some_and(|(f, _)| names_field(f, errors));
    html! {
        div.row {
            label for=(id) { (label) }
            input id=(id) name=(name) value=(form.value(name)) placeholder=(hint)
                aria-invalid=(if invalid { "true" } else { "false" })
                aria-describedby=(format!("{id}-error"));
            (field_error(form, &id, errors))
        }
    }
}

fn warnings_list(doc: &Value) -> Markup {
    let warnings = warnings_of(doc);
    html! {
        @if !warnings.is_empty() {
            ul.warning aria-label="Warnings" { @for w in &warnings { li.warning { "⚠ " (w) } } }
        }
    }
}

fn downloads(links: &[(&str, String)]) -> Markup {
    html! {
        p { "Download: " @for (name, href) in links { a href=(href) download { (name) } " " } }
    }
}

const UPLOAD_FIELDS: [&str; 15] = [
    "file",
    "variable",
    "label",
    "condition",
    "mass_kg",
    "height_m",
    "subject",
    "sample_rate_hz",
    "unit",
    "time_column",
    "stimulus_column",
    "response_column",
    "cycle_samples",
    "preset",
    "prts",
];

pub fn index(list: &Value, upload: &FormState, group: &FormState) -> Markup {
    let items = list["items"].as_array().cloned().unwrap_or_default();
    layout(
        "swayid",
        html! {
            h2 { "Upload a trial" }
            form method="post" action="/ui/recordings" enctype="multipart/form-data" aria-label="Upload a trial" {
                (csrf_input())
                (form_error(upload, &UPLOAD_FIELDS))
                div.row {
                    label for="f-file" { "Recording file (CSV, JSON, MATLAB .mat or C3D)" }
                    input id="f-file" type="file" name="file" accept=".csv,.json,.txt,.mat,.c3d,text/csv,application/json"
                        aria-describedby="f-file-error";
                    (field_error(upload, "f-file", &["file", "body", "recording", "samples", "stimulus", "response", "time"]))
                }
                (input(upload, "label", "Label", "e.g. S01 eyes closed", &["label"]))
                (input(upload, "condition", "Condition", "e.g. eyes-closed", &["condition"]))
                fieldset {
                    legend { "Subject" }
                    (input(upload, "mass_kg", "Body mass (kg)", "75", &["mass_kg", "subject"]))
                    (input(upload, "height_m", "Height (m)", "1.80", &["height_m"]))
                }
                fieldset {
                    legend { "Columns and sampling (by name or 1-based position; MAT and C3D by label)" }
                    (input(upload, "sample_rate_hz", "Sample rate (Hz)", "from the time column", &["sample_rate_hz"]))
                    div.row {
                        label for="f-unit" { "Angle unit" }
                        select id="f-unit" name="unit" {
                            option value="deg" selected[upload.value("unit") != "rad"] { "degrees" }
                            option value="rad" selected[upload.value("unit") == "rad"] { "radians" }
                        }
                        (field_error(upload, "f-unit", &["unit"]))
                    }
                    (input(upload, "variable", "MAT variable", "MAT files with several variables", &["variable"]))
                    (input(upload, "time_column", "Time column", "time", &["time_column"]))
                    (input(upload, "stimulus_column", "Stimulus (SS) column", "stimulus", &["stimulus_column"]))
                    (input(upload, "response_column", "Response (BS) column", "response", &["response_column"]))
                    (input(upload, "preset", "PRTS preset", "e.g. prts-80", &["preset", "prts"]))
                    (input(upload, "cycle_samples", "Samples per cycle", "e.g. 2000", &["cycle_samples"]))
                }
                button type="submit" { "Upload" }
            }
            h2 { "Recordings" }
            @if items.is_empty() {
                p { "No recordings yet." }
            } @else {
                form method="post" action="/ui/groups" aria-label="Build a group" {
                    (csrf_input())
                    table {
                        thead { tr { th { "Group" } th { "Label" } th { "Condition" } th { "Uploaded" } th { "Cycles" } th { "Warnings" } } }
                        tbody {
                            @for r in &items {
                                @let id = r["id"].as_str().unwrap_or("");
                                @let name = r["label"].as_str().unwrap_or(id);
                                tr {
                                    td { input type="checkbox" name="recording_ids" value=(id) id=(format!("g-{id}")) aria-label=(format!("Add {name} to the group")); }
                                    td { a href=(format!("/ui/recordings/{id}")) { (name) } }
                                    td { (r["condition"].as_str().unwrap_or("")) }
                                    td { (r["created_at"].as_str().unwrap_or("")) }
                                    td { (r["summary"]["cycles_analysed"]) }
                                    td { (warnings_list(r)) (warnings_list(&r["summary"])) }
                                }
                            }
                        }
                    }
                    h2 { "Build a group from the selected recordings" }
                    (form_error(group, &["label", "recording_ids"]))
                    (input_with_id(group, "g-label", "label", "Group label", "e.g. eyes-closed", &["label", "recording_ids"]))
                    button type="submit" { "Build group" }
                }
            }
        },
    )
}

fn model_names(models: &Value) -> Vec<String> {
    models["models"]
        .as_array()
        .map(|m| {
            m.iter()
                .filter_map(|m| m["name"].as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_else(|| vec!["ic".to_string()])
}

const FIT_FIELDS: [&str; 8] = [
    "model", "fixed", "bounds", "band_hz", "mass_kg", "height_m", "subject", "initial",
];

fn fit_form(action: &str, models: &Value, form: &FormState) -> Markup {
    html! {
        form method="post" action=(action) aria-label="Run a fit" {
            (csrf_input())
            (form_error(form, &FIT_FIELDS))
            div.row {
                label for="f-model" { "Model" }
                select id="f-model" name="model" {
                    @for name in model_names(models) {
                        option value=(name) selected[form.value("model") == name] { (name) }
                    }
                }
                (field_error(form, "f-model", &["model"]))
            }
            (input(form, "fixed", "Fixed parameters", "e.g. Kf=0, tau_f=20", &["fixed"]))
            (input(form, "bounds", "Bounds", "e.g. Kp=100..3000", &["bounds"]))
            fieldset {
                legend { "Fit band (Hz)" }
                (input(form, "band_lo_hz", "From (Hz)", "0.05", &["band_hz"]))
                (input(form, "band_hi_hz", "To (Hz)", "2.05", &[]))
            }
            fieldset {
                legend { "Subject (if the recording has none)" }
                (input(form, "mass_kg", "Body mass (kg)", "75", &["mass_kg", "subject"]))
                (input(form, "height_m", "Height (m)", "1.80", &["height_m"]))
            }
            button type="submit" { "Run fit" }
        }
    }
}

fn fits_table(fits: &Value) -> Markup {
    let items = fits["items"].as_array().cloned().unwrap_or_default();
    html! {
        @if items.is_empty() { p { "No fits yet." } } @else {
            table {
                thead { tr { th { "Fit" } th { "Model" } th { "VAF (%)" } th { "Created" } } }
                tbody {
                    @for f in &items {
                        @let id = f["id"].as_str().unwrap_or("");
                        tr {
                            td { a href=(format!("/ui/fits/{id}")) { (id) } }
                            td { (f["model"].as_str().unwrap_or("")) }
                            td { (f["vaf_pct"].as_f64().map_or("—".to_string(), |v| format!("{v:.1}"))) }
                            td { (f["created_at"].as_str().unwrap_or("")) }
                        }
                    }
                }
            }
        }
    }
}

fn figure_links(base: &str) -> Vec<(&'static str, String)> {
    vec![
        ("SVG", format!("{base}.svg")),
        ("PNG", format!("{base}.png")),
        ("PDF", format!("{base}.pdf")),
    ]
}

pub fn recording(
    id: &str,
    stored: &Value,
    fits: &Value,
    models: &Value,
    form: &FormState,
) -> Markup {
    let name = stored["label"].as_str().unwrap_or(id);
    let s = &stored["summary"];
    let frf = format!("/v1/recordings/{id}/frf");
    let mut links = vec![
        ("FRF JSON", frf.clone()),
        ("FRF CSV", format!("/ui/recordings/{id}/frf.csv")),
        ("recording JSON", format!("/v1/recordings/{id}")),
    ];
    links.extend(figure_links(&frf));
    layout(
        &format!("Recording {name}"),
        html! {
            dl {
                dt { "Condition" } dd { (stored["condition"].as_str().unwrap_or("—")) }
                dt { "Uploaded" } dd { (stored["created_at"].as_str().unwrap_or("")) }
                dt { "Samples" } dd { (s["samples"]) " at " (s["sample_rate_hz"]) " Hz (" (s["duration_s"]) " s)" }
                dt { "Cycles analysed" } dd { (s["cycles_analysed"]) " of " (s["cycles_found"]) }
                dt { "Even-harmonic response power" } dd data-value=(s["even_harmonic_power_pct"]) {
                    (s["even_harmonic_power_pct"].as_f64().map_or(String::new(), |v| format!("{v:.2} %")))
                }
            }
            (warnings_list(stored)) (warnings_list(s))
            h2 { "FRF" }
            img.figure id="frf-plot" src=(format!("{frf}.svg")) alt=(format!("Bode plot of the FRF of {name}: gain, phase and coherence against frequency"));
            (downloads(&links))
            h2 { "Run a fit" }
            (fit_form(&format!("/ui/recordings/{id}/fits"), models, form))
            h2 { "Fits" }
            (fits_table(fits))
        },
    )
}

/// A parameter's value and SEM at the SEM's precision.
fn parameter_row(id: &str, p: &Value) -> Markup {
    let value = p["value"].as_f64().unwrap_or(f64::NAN);
    let unit = p["unit"].as_str().unwrap_or("");
    let unit = if unit == "1" { "" } else { unit };
    let fixed = p["fixed"].as_bool().unwrap_or(false);
    let at_bound = p["at_bound"].as_bool().unwrap_or(false);
    let (shown, sem) = match p["sem"].as_f64() {
        Some(sem) => {
            let (v, s) = with_sem(value, sem);
            (v, Some(s))
        }
        None => (significant(value, 3), None),
    };
    html! {
        tr data-parameter=(id) {
            th scope="row" { (id) }
            td.value data-value=(p["value"]) { (shown) }
            td.sem data-value=(p["sem"]) {
                @match (&sem, fixed) {
                    (_, true) => { "fixed" }
                    (Some(s), _) => { "± " (s) }
                    (None, _) => { span.warning { "not identified" } }
                }
            }
            td { (unit) }
            td { @if at_bound { span.warning { "⚠ at bound" } } }
        }
    }
}

pub fn fit(id: &str, stored: &Value) -> Markup {
    let target = match (stored["recording_id"].as_str(), stored["group_id"].as_str()) {
        (Some(r), _) => html! { "recording " a href=(format!("/ui/recordings/{r}")) { (r) } },
        (_, Some(g)) => html! { "group " a href=(format!("/ui/groups/{g}")) { (g) } },
        _ => html! {},
    };
    let parameters = stored["parameters"]
        .as_object()
        .cloned()
        .unwrap_or_default();
    let base = format!("/v1/fits/{id}");
    let mut links = vec![
        ("JSON", base.clone()),
        ("parameters CSV", format!("/ui/fits/{id}/parameters.csv")),
    ];
    links.extend(
        figure_links(&format!("{base}/bode"))
            .into_iter()
            .map(|(k, v)| {
                (
                    match k {
                        "SVG" => "Bode SVG",
                        "PNG" => "Bode PNG",
                        _ => "Bode PDF",
                    },
                    v,
                )
            }),
    );
    links.extend(
        figure_links(&format!("{base}/timeseries"))
            .into_iter()
            .map(|(k, v)| {
                (
                    match k {
                        "SVG" => "time SVG",
                        "PNG" => "time PNG",
                        _ => "time PDF",
                    },
                    v,
                )
            }),
    );
    let vaf = stored["vaf_pct"].as_f64();
    layout(
        &format!(
            "Fit of the {} model",
            stored["model"].as_str().unwrap_or("")
        ),
        html! {
            p { "Fitted to " (target) ", band " (stored["band_hz"][0]) "–" (stored["band_hz"][1]) " Hz (" (stored["frequencies_used"]) " frequencies)." }
            p { "VAF: " strong id="vaf" data-value=(stored["vaf_pct"]) { (vaf.map_or("not available".to_string(), |v| format!("{v:.1} %"))) } }
            table id="parameters" {
                caption { "Parameters, value ± SEM (eq. 7 of the method paper)" }
                thead { tr { th { "Parameter" } th { "Value" } th { "SEM" } th { "Unit" } th { "Flags" } } }
                tbody { @for (pid, p) in &parameters { (parameter_row(pid, p)) } }
            }
            @if let Some(note) = stored["sem_note"].as_str() { p.warning { "⚠ " (note) } }
            (warnings_list(stored))
            h2 { "Bode plot" }
            img.figure id="bode-plot" src=(format!("{base}/bode.svg")) alt="Bode plot of the FRF with the fitted model's curve and parameters";
            h2 { "Time series" }
            img.figure id="timeseries-plot" src=(format!("{base}/timeseries.svg")) alt="Cycle-averaged stimulus and response with the fitted model's response";
            (downloads(&links))
        },
    )
}

pub fn group(id: &str, stored: &Value, fits: &Value, models: &Value, form: &FormState) -> Markup {
    let label = stored["label"].as_str().unwrap_or(id);
    let members = stored["members"].as_array().cloned().unwrap_or_default();
    let base = format!("/v1/groups/{id}/frf");
    let mut links = vec![
        ("group JSON", format!("/v1/groups/{id}")),
        ("FRF CSV", format!("/ui/groups/{id}/frf.csv")),
    ];
    links.extend(figure_links(&base));
    layout(
        &format!("Group {label}"),
        html! {
            p { (members.len()) @if members.len() == 1 { " member: " } @else { " members: " }
                @for m in &members { @let mid = m.as_str().unwrap_or(""); a href=(format!("/ui/recordings/{mid}")) { (mid) } " " }
            }
            (warnings_list(stored))
            h2 { "Averaged FRF (±1 SD between subjects)" }
            img.figure id="group-plot" src=(format!("{base}.svg")) alt=(format!("Bode plot of the averaged FRF of group {label} with the between-subject spread"));
            p { "95 % CI of the mean instead: " a href=(format!("{base}.svg?spread=ci95")) { "SVG" } }
            (downloads(&links))
            h2 { "Fit the averaged FRF" }
            (fit_form(&format!("/ui/groups/{id}/fits"), models, form))
            h2 { "Fits" }
            (fits_table(fits))
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn upload_error(field: &str, detail: &str) -> String {
        let form = FormState {
            values: serde_json::Map::new(),
            error: Some((field.to_string(), detail.to_string())),
        };
        index(
            &serde_json::json!({"items": []}),
            &form,
            &FormState::default(),
        )
        .into_string()
    }

    #[test]
    fn a_form_error_names_its_field_once() {
        // A MAT reader error names the MAT variable as its field and starts
        // its detail with it; the page used to print `trial: trial: …`.
        let page = upload_error("trial", "trial: the matrix has 3 columns, needs 2");
        assert!(
            page.contains(">trial: the matrix has 3 columns, needs 2<"),
            "{page}"
        );
        assert!(!page.contains("trial: trial:"), "{page}");
        // A detail that does not start with its field gets it in front.
        let page = upload_error("skip_rows", "past the end of the file");
        assert!(
            page.contains(">skip_rows: past the end of the file<"),
            "{page}"
        );
        // A field that is only a prefix of the detail's first word is not
        // taken for it.
        let page = upload_error("skip", "skip_rows: past the end");
        assert!(page.contains(">skip: skip_rows: past the end<"), "{page}");
    }
}
