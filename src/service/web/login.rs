//! Logging in to the web pages with an access token: `GET /login` (the form),
//! `POST /login` (the token checked as the API checks it, exchanged for a
//! session cookie: HttpOnly so that no script reads it, SameSite=Strict so
//! that no other site's page sends it) and `POST /logout` (the cookie
//! cleared; CSRF-checked like every form behind the login). The token
//! itself is never kept in the browser.
//!
//! The login form has no session to tie a CSRF token to, so it carries a
//! random nonce that the login page also sets as a SameSite=Strict cookie
//! (double submit): a form posted from another site arrives without that
//! cookie and is refused, so no site can log a visitor in with a token of
//! its choosing (and have their uploads stored under it).

use super::{csrf_refused, page, pages, Session};
use crate::service::auth::{self, AuthMode, Refusal};
use crate::service::{ApiError, AppState};
use axum::extract::{Form, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Redirect, Response};

/// The cookie holding the login form's nonce.
const LOGIN_COOKIE: &str = "swayid_login";

/// The login page with its nonce: the one the browser holds, else a new one
/// set as a cookie.
fn login_page(status: StatusCode, error: Option<&str>, headers: &HeaderMap) -> Response {
    if let Some(nonce) = auth::cookie(headers, LOGIN_COOKIE) {
        return page(status, pages::login(error, nonce));
    }
    let nonce = match crate::auth::nonce() {
        Ok(nonce) => nonce,
        Err(e) => return ApiError::internal(e.to_string()).into_response(),
    };
    let mut response = page(status, pages::login(error, &nonce));
    let cookie =
        format!("{LOGIN_COOKIE}={nonce}; HttpOnly; SameSite=Strict; Path=/login; Max-Age=3600");
    if let Ok(value) = HeaderValue::from_str(&cookie) {
        response.headers_mut().insert(header::SET_COOKIE, value);
    }
    response
}

pub async fn show(State(state): State<AppState>, headers: HeaderMap) -> Response {
    if state.security.auth == AuthMode::Off {
        return Redirect::to("/").into_response();
    }
    login_page(StatusCode::OK, None, &headers)
}

pub async fn log_in(
    State(state): State<AppState>,
    headers: HeaderMap,
    Form(fields): Form<Vec<(String, String)>>,
) -> Response {
    if state.security.auth == AuthMode::Off {
        return Redirect::to("/").into_response();
    }
    let nonce = auth::cookie(&headers, LOGIN_COOKIE);
    if nonce.is_none() || nonce != super::csrf_of(&fields) {
        return login_page(
            StatusCode::FORBIDDEN,
            Some("this login form was not sent from this server's login page (or is older than an hour); send it again from this page"),
            &headers,
        );
    }
    let token = fields
        .iter()
        .find(|(k, _)| k == "token")
        .map_or("", |(_, v)| v.trim());
    let (principal, stored_hash) = match auth::verify_token(&state, token).await {
        Ok(verified) => verified,
        Err(Refusal::Unauthorized(detail)) => {
            return login_page(StatusCode::UNAUTHORIZED, Some(&detail), &headers)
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
