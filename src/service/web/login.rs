//! Logging in to the web pages with an access token: `GET /login` (the form),
//! `POST /login` (the token checked as the API checks it, exchanged for a
//! session cookie: HttpOnly so that no script reads it, SameSite=Strict so
//! that no other site's page sends it) and `POST /logout` (the cookie
//! cleared; CSRF-checked like every form behind the login). The token
//! itself is never kept in the browser.

use super::{csrf_refused, page, pages, Session};
use crate::service::auth::{self, AuthMode, Refusal};
use crate::service::{ApiError, AppState};
use axum::extract::{Form, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Redirect, Response};

pub async fn show(State(state): State<AppState>) -> Response {
    if state.security.auth == AuthMode::Off {
        return Redirect::to("/").into_response();
    }
    page(StatusCode::OK, pages::login(None))
}

pub async fn log_in(
    State(state): State<AppState>,
    Form(fields): Form<Vec<(String, String)>>,
) -> Response {
    if state.security.auth == AuthMode::Off {
        return Redirect::to("/").into_response();
    }
    let token = fields
        .iter()
        .find(|(k, _)| k == "token")
        .map_or("", |(_, v)| v.trim());
    let (principal, stored_hash) = match auth::verify_token(&state, token).await {
        Ok(verified) => verified,
        Err(Refusal::Unauthorized(detail)) => {
            return page(StatusCode::UNAUTHORIZED, pages::login(Some(&detail)))
        }
        Err(Refusal::Store(e)) => return ApiError::from(e).into_response(),
    };
    let cookie = match auth::session_set_cookie(&principal.token_id, &stored_hash) {
        Ok(cookie) => cookie,
        Err(e) => return ApiError::internal(e.to_string()).into_response(),
    };
    let mut response = Redirect::to("/").into_response();
    if let Ok(value) = HeaderValue::from_str(&cookie) {
        response.headers_mut().insert(header::SET_COOKIE, value);
    }
    response
}

pub async fn log_out(session: Session, Form(fields): Form<Vec<(String, String)>>) -> Response {
    if let Some(refused) = csrf_refused(&session, super::csrf_of(&fields)) {
        return refused;
    }
    let mut response = Redirect::to("/login").into_response();
    if let Ok(value) = HeaderValue::from_str(&auth::session_clear_cookie()) {
        response.headers_mut().insert(header::SET_COOKIE, value);
    }
    response
}
