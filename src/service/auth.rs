//! Who may reach the service and from where: access tokens on the API
//! (`--auth tokens`), web sessions with CSRF tokens for the pages, the Host
//! header check against DNS rebinding (`--allowed-host`) and CORS
//! (`--cors-origin`). Tokens themselves (format, hashing, session values)
//! are `crate::auth`'s; this module applies them to requests.
//!
//! With `--auth tokens` every `/v1` request and `/metrics` need
//! `Authorization: Bearer <token>` of a sufficient scope: read for GET (and
//! HEAD), write for POST, admin for DELETE. A missing or unknown token is a
//! 401 with `WWW-Authenticate: Bearer` (RFC 6750), a revoked one too; a
//! token of too small a scope is a 403 naming the scope needed. `/healthz`,
//! `/readyz`, `/openapi.yaml` and the login page stay open. The web pages
//! take a session cookie (HttpOnly, SameSite=Strict) got by logging in with
//! a token; the cookie also authorises the GETs the pages' images and
//! download links make, never a POST or DELETE on `/v1`.
//!
//! A request that changes something and carries an `Origin` that is
//! neither this server's nor a `--cors-origin` is a 403: a page on another
//! site may send a form or a simple `fetch` to a loopback service without
//! reading the answer, and CORS alone does not stop that.
//!
//! The Host check answers 421 (Misdirected Request: this server will not
//! answer for that authority, RFC 9110 §15.5.20) to a request whose Host is
//! not an allowed name: a page on another site that re-points its own name
//! at 127.0.0.1 (DNS rebinding) sends its own name as Host, so it cannot
//! read or change a loopback service even without tokens. The liveness and
//! readiness probes are exempt: load balancers probe by address, and they
//! reveal nothing.

use super::error::ApiError;
use super::AppState;
use crate::auth::{self, Scope, SessionCookie};
use crate::store::StoreError;
use axum::extract::{FromRequestParts, Request, State};
use axum::http::request::Parts;
use axum::http::{header, HeaderMap, HeaderValue, Method, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Redirect, Response};
use std::convert::Infallible;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// Whether requests need tokens.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AuthMode {
    /// Anyone who reaches the port may do anything (the default; `swayid
    /// serve` allows it on loopback addresses only, unless
    /// `--insecure-no-auth`).
    #[default]
    Off,
    /// `--auth tokens`.
    Tokens,
}

/// The access settings of one server (`swayid serve` flags).
#[derive(Debug, Clone, Default)]
pub struct Security {
    pub auth: AuthMode,
    /// Host names (without port; IPv6 in brackets) requests may carry.
    /// Empty: `localhost` and the address the server is bound to (for an
    /// unspecified address, 127.0.0.1 and [::1]), filled in by `serve`.
    pub allowed_hosts: Vec<String>,
    /// Origins (`scheme://host[:port]`) allowed cross-origin requests; none
    /// by default, and then no CORS headers are sent at all.
    pub cors_origins: Vec<HeaderValue>,
}

impl Security {
    /// The allowed hosts for a server bound to `ip`, if none were given.
    pub fn with_default_hosts(mut self, ip: std::net::IpAddr) -> Security {
        if self.allowed_hosts.is_empty() {
            self.allowed_hosts.push("localhost".into());
            if ip.is_unspecified() {
                self.allowed_hosts.push("127.0.0.1".into());
                self.allowed_hosts.push("[::1]".into());
            } else {
                self.allowed_hosts.push(host_of_ip(ip));
            }
        }
        self
    }
}

fn host_of_ip(ip: std::net::IpAddr) -> String {
    match ip {
        std::net::IpAddr::V4(ip) => ip.to_string(),
        std::net::IpAddr::V6(ip) => format!("[{ip}]"),
    }
}

/// The host name of a Host header value (or an allowed-host entry): the
/// port removed, lower case.
pub fn host_name(authority: &str) -> String {
    let authority = authority.trim();
    let host = if let Some(end) = authority.strip_prefix('[').and_then(|r| r.find(']')) {
        &authority[..end + 2]
    } else {
        authority.split(':').next().unwrap_or(authority)
    };
    host.to_ascii_lowercase()
}

/// An `--allowed-host` entry as [`host_name`] writes Host headers: a bare
/// IPv6 address gets its brackets.
pub fn allowed_host(entry: &str) -> String {
    match entry.trim().parse::<std::net::IpAddr>() {
        Ok(ip) => host_of_ip(ip),
        Err(_) => host_name(entry),
    }
}

/// The token behind an authenticated request: its id (never its secret) and
/// scope. Handlers store the id as `created_by_token`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Principal {
    pub token_id: String,
    pub scope: Scope,
}

/// Marks a request the web pages send through the router on behalf of a
/// logged-in user (carrying that user's principal, if auth is on). Only
/// code in this process can set it: it is an extension, not a header.
#[derive(Debug, Clone)]
pub(crate) struct Internal(pub Option<Principal>);

/// A web session (logged in with a token): its cookie and the token's
/// stored hash that signs the cookie and the CSRF token.
#[derive(Debug, Clone)]
pub struct WebSession {
    pub principal: Principal,
    cookie: String,
    stored_hash: String,
}

impl WebSession {
    /// The CSRF token every form of this session carries.
    pub fn csrf(&self) -> String {
        SessionCookie::parse(&self.cookie).map_or_else(String::new, |c| c.csrf(&self.stored_hash))
    }

    /// Whether a submitted form's CSRF token is this session's.
    pub fn csrf_matches(&self, given: &str) -> bool {
        SessionCookie::parse(&self.cookie).is_some_and(|c| c.csrf_matches(&self.stored_hash, given))
    }
}

/// The session a web page is drawn for: the pages' forms put its CSRF token
/// in a hidden field, and the API requests the page makes carry its
/// principal.
#[derive(Debug, Clone)]
pub(crate) struct PageSession {
    pub csrf: String,
    pub principal: Principal,
}

tokio::task_local! {
    pub(crate) static PAGE: PageSession;
}

/// The token id of the request's caller, if it authenticated: what a
/// handler stores as `created_by_token`.
#[derive(Debug, Clone, Default)]
pub struct Caller(pub Option<String>);

impl<S: Send + Sync> FromRequestParts<S> for Caller {
    type Rejection = Infallible;

    async fn from_request_parts(parts: &mut Parts, _: &S) -> Result<Self, Self::Rejection> {
        Ok(Caller(
            parts
                .extensions
                .get::<Principal>()
                .map(|p| p.token_id.clone()),
        ))
    }
}

/// The session cookie's name.
pub const SESSION_COOKIE: &str = "swayid_session";

/// How long a web session lasts.
pub const SESSION_LIFETIME: Duration = Duration::from_secs(12 * 3600);

/// The realm of every `WWW-Authenticate` challenge.
const REALM: &str = "swayid";

fn now_unix_s() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// 401 with a Bearer challenge (RFC 6750 §3).
fn unauthorized(detail: impl Into<String>, error: Option<&str>) -> Response {
    let challenge = match error {
        Some(error) => format!("Bearer realm=\"{REALM}\", error=\"{error}\""),
        None => format!("Bearer realm=\"{REALM}\""),
    };
    let mut response = ApiError::unauthorized(detail).into_response();
    if let Ok(value) = HeaderValue::from_str(&challenge) {
        response
            .headers_mut()
            .insert(header::WWW_AUTHENTICATE, value);
    }
    response
}

/// What a request on the API needs, by method.
fn needed_scope(method: &Method) -> Scope {
    match *method {
        Method::POST => Scope::Write,
        Method::DELETE => Scope::Admin,
        _ => Scope::Read,
    }
}

/// Why a presented token does not authorise.
pub enum Refusal {
    /// Missing, malformed, unknown or revoked: 401.
    Unauthorized(String),
    /// The store could not be asked.
    Store(StoreError),
}

/// The principal of a token's text, if it is a live token.
pub async fn verify_token(state: &AppState, token: &str) -> Result<(Principal, String), Refusal> {
    let Some((id, secret)) = auth::split_token(token) else {
        return Err(Refusal::Unauthorized(format!(
            "the bearer token is not a swayid token (they read {}<16 hex digits>_<64 hex digits>)",
            auth::TOKEN_PREFIX
        )));
    };
    let stored = match state.store.get_token(id.to_string()).await {
        Ok(stored) => stored,
        Err(StoreError::NotFound { .. }) => {
            return Err(Refusal::Unauthorized("unknown or revoked token".into()))
        }
        Err(e) => return Err(Refusal::Store(e)),
    };
    // One answer for unknown, wrong and revoked tokens: which of them it
    // is would tell an attacker which ids exist.
    if stored.revoked_at.is_some() || !auth::secret_matches(&stored.salt, &stored.hash, secret) {
        return Err(Refusal::Unauthorized("unknown or revoked token".into()));
    }
    let Some(scope) = Scope::parse(&stored.scope) else {
        return Err(Refusal::Store(StoreError::Corrupt {
            entity: "token",
            id: stored.id,
            reason: format!("scope {:?}", stored.scope),
        }));
    };
    Ok((
        Principal {
            token_id: stored.id,
            scope,
        },
        stored.hash,
    ))
}

fn bearer(headers: &HeaderMap) -> Option<Result<&str, ()>> {
    let value = headers.get(header::AUTHORIZATION)?;
    let Ok(text) = value.to_str() else {
        return Some(Err(()));
    };
    match text.split_once(' ') {
        Some((scheme, token)) if scheme.eq_ignore_ascii_case("bearer") => Some(Ok(token.trim())),
        _ => Some(Err(())),
    }
}

pub(crate) fn cookie<'a>(headers: &'a HeaderMap, name: &str) -> Option<&'a str> {
    headers
        .get_all(header::COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(';'))
        .filter_map(|pair| pair.trim().split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v)
}

/// The live web session of a request's cookie, if any.
async fn session(state: &AppState, headers: &HeaderMap) -> Result<Option<WebSession>, StoreError> {
    let Some(value) = cookie(headers, SESSION_COOKIE) else {
        return Ok(None);
    };
    let Some(parsed) = SessionCookie::parse(value) else {
        return Ok(None);
    };
    if parsed.expires_unix_s <= now_unix_s() {
        return Ok(None);
    }
    let stored = match state.store.get_token(parsed.token_id.to_string()).await {
        Ok(stored) => stored,
        Err(StoreError::NotFound { .. }) => return Ok(None),
        Err(e) => return Err(e),
    };
    let Some(scope) = Scope::parse(&stored.scope) else {
        return Ok(None);
    };
    if stored.revoked_at.is_some() || !parsed.verify(&stored.hash) {
        return Ok(None);
    }
    Ok(Some(WebSession {
        principal: Principal {
            token_id: stored.id,
            scope,
        },
        cookie: value.to_string(),
        stored_hash: stored.hash,
    }))
}

/// Paths anyone may reach when auth is on.
fn is_open(path: &str) -> bool {
    matches!(path, "/healthz" | "/readyz" | "/openapi.yaml" | "/login")
}

fn is_api(path: &str) -> bool {
    path.starts_with("/v1/") || path == "/v1" || path == "/metrics"
}

/// The token check (see the module's documentation).
pub async fn authenticate(
    State(state): State<AppState>,
    mut request: Request,
    next: Next,
) -> Response {
    if let Some(Internal(principal)) = request.extensions().get::<Internal>().cloned() {
        if let Some(principal) = principal {
            request.extensions_mut().insert(principal);
        }
        return next.run(request).await;
    }
    if state.security.auth == AuthMode::Off {
        return next.run(request).await;
    }
    let path = request.uri().path().to_string();
    if is_open(&path) {
        return next.run(request).await;
    }
    // Anyone logged in may log out.
    let needed = if path == "/logout" {
        Scope::Read
    } else {
        needed_scope(request.method())
    };
    if is_api(&path) {
        let principal = match bearer(request.headers()) {
            Some(Ok(token)) => match verify_token(&state, token).await {
                Ok((principal, _)) => principal,
                Err(Refusal::Unauthorized(detail)) => {
                    return unauthorized(detail, Some("invalid_token"))
                }
                Err(Refusal::Store(e)) => return ApiError::from(e).into_response(),
            },
            Some(Err(())) => {
                return unauthorized(
                    "the Authorization header is not `Bearer <token>`",
                    Some("invalid_request"),
                )
            }
            // The pages' images and downloads: a session may read.
            None if matches!(*request.method(), Method::GET | Method::HEAD) => {
                match session(&state, request.headers()).await {
                    Ok(Some(session)) => session.principal,
                    Ok(None) => {
                        return unauthorized(
                            "this server needs an access token: send Authorization: Bearer <token> (tokens are made with `swayid token create`)",
                            None,
                        )
                    }
                    Err(e) => return ApiError::from(e).into_response(),
                }
            }
            None => {
                return unauthorized(
                    "this server needs an access token: send Authorization: Bearer <token> (tokens are made with `swayid token create`)",
                    None,
                )
            }
        };
        if !principal.scope.allows(needed) {
            let mut response = ApiError::forbidden(format!(
                "{} {path} needs a token of scope {needed} (or above); token {} has scope {}",
                request.method(),
                principal.token_id,
                principal.scope
            ))
            .into_response();
            let challenge = format!(
                "Bearer realm=\"{REALM}\", error=\"insufficient_scope\", scope=\"{needed}\""
            );
            if let Ok(value) = HeaderValue::from_str(&challenge) {
                response
                    .headers_mut()
                    .insert(header::WWW_AUTHENTICATE, value);
            }
            return response;
        }
        request.extensions_mut().insert(principal);
        return next.run(request).await;
    }
    // A web page: the session cookie, else the login page.
    let session = match session(&state, request.headers()).await {
        Ok(Some(session)) => session,
        Ok(None) => return Redirect::to("/login").into_response(),
        Err(e) => return ApiError::from(e).into_response(),
    };
    if !session.principal.scope.allows(needed) {
        return (
            StatusCode::FORBIDDEN,
            super::web::forbidden_page(&format!(
                "this needs a token of scope {needed} (or above); you are logged in with token {} of scope {}",
                session.principal.token_id, session.principal.scope
            )),
        )
            .into_response();
    }
    let page = PageSession {
        csrf: session.csrf(),
        principal: session.principal.clone(),
    };
    request.extensions_mut().insert(session.principal.clone());
    request.extensions_mut().insert(session);
    PAGE.scope(page, next.run(request)).await
}

/// The Host check (see the module's documentation).
pub async fn check_host(State(state): State<AppState>, request: Request, next: Next) -> Response {
    if request.extensions().get::<Internal>().is_some()
        || matches!(request.uri().path(), "/healthz" | "/readyz")
    {
        return next.run(request).await;
    }
    let given = request
        .headers()
        .get(header::HOST)
        .and_then(|v| v.to_str().ok())
        .map(str::to_string)
        .or_else(|| request.uri().authority().map(|a| a.to_string()));
    let Some(given) = given else {
        return ApiError::misdirected(
            "the request has no Host header; this server answers only requests that name it",
        )
        .with_field("Host")
        .into_response();
    };
    let host = host_name(&given);
    if state.security.allowed_hosts.contains(&host) {
        if let Some(refused) = foreign_origin(&state.security, &request) {
            return refused;
        }
        return next.run(request).await;
    }
    ApiError::misdirected(format!(
        "Host {given:?} is not a name this server answers to (allowed: {}); a page on another site that points its own name at this address (DNS rebinding) is refused this way. Start the server with --allowed-host {host} if that name is its own",
        state.security.allowed_hosts.join(", ")
    ))
    .with_field("Host")
    .into_response()
}

/// 403 for a request that changes something (not GET, HEAD or OPTIONS)
/// sent by a page of another origin. CORS keeps other sites from reading
/// answers, not from sending a plain form or `fetch` that changes data;
/// browsers name the page's origin in `Origin` on such requests, so one
/// that is neither this server's nor a `--cors-origin` is refused here,
/// with or without tokens.
fn foreign_origin(security: &Security, request: &Request) -> Option<Response> {
    if matches!(
        *request.method(),
        Method::GET | Method::HEAD | Method::OPTIONS
    ) {
        return None;
    }
    let origin = request.headers().get(header::ORIGIN)?;
    if security.cors_origins.contains(origin) {
        return None;
    }
    let text = origin.to_str().unwrap_or("");
    let authority = text
        .strip_prefix("https://")
        .or_else(|| text.strip_prefix("http://"));
    if authority.is_some_and(|a| security.allowed_hosts.contains(&host_name(a))) {
        return None;
    }
    Some(
        ApiError::forbidden(format!(
            "{} from a page of origin {text:?}: this server takes changes only from its own pages and the --cors-origin origins",
            request.method()
        ))
        .with_field("Origin")
        .into_response(),
    )
}

/// The CORS layer for the allowed origins, or none (no CORS headers at
/// all, so browsers keep other origins out).
pub fn cors_layer(security: &Security) -> Option<tower_http::cors::CorsLayer> {
    use tower_http::cors::{AllowOrigin, CorsLayer};
    if security.cors_origins.is_empty() {
        return None;
    }
    let request_id = header::HeaderName::from_static("x-request-id");
    Some(
        CorsLayer::new()
            .allow_origin(AllowOrigin::list(security.cors_origins.clone()))
            .allow_methods([Method::GET, Method::POST, Method::DELETE])
            .allow_headers([
                header::AUTHORIZATION,
                header::CONTENT_TYPE,
                request_id.clone(),
            ])
            .expose_headers([header::LOCATION, header::WWW_AUTHENTICATE, request_id])
            .max_age(Duration::from_secs(600)),
    )
}

/// The `Set-Cookie` value of a new session for a token.
pub fn session_set_cookie(token_id: &str, stored_hash: &str) -> Result<String, auth::RandomError> {
    let expires = now_unix_s() + SESSION_LIFETIME.as_secs();
    let value = auth::session_cookie(token_id, stored_hash, expires)?;
    Ok(format!(
        "{SESSION_COOKIE}={value}; HttpOnly; SameSite=Strict; Path=/; Max-Age={}",
        SESSION_LIFETIME.as_secs()
    ))
}

/// The `Set-Cookie` value that ends a session in the browser.
pub fn session_clear_cookie() -> String {
    format!("{SESSION_COOKIE}=; HttpOnly; SameSite=Strict; Path=/; Max-Age=0")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn host_names_drop_the_port() {
        assert_eq!(host_name("LocalHost:8080"), "localhost");
        assert_eq!(host_name("127.0.0.1"), "127.0.0.1");
        assert_eq!(host_name("[::1]:8080"), "[::1]");
        assert_eq!(host_name("evil.example:80"), "evil.example");
        assert_eq!(allowed_host("::1"), "[::1]");
        assert_eq!(allowed_host("[::1]:8080"), "[::1]");
        assert_eq!(allowed_host("Swayid.Lab.Example"), "swayid.lab.example");
    }

    #[test]
    fn default_hosts_follow_the_bind_address() {
        let loopback = Security::default().with_default_hosts("127.0.0.1".parse().unwrap());
        assert_eq!(loopback.allowed_hosts, ["localhost", "127.0.0.1"]);
        let any = Security::default().with_default_hosts("0.0.0.0".parse().unwrap());
        assert_eq!(any.allowed_hosts, ["localhost", "127.0.0.1", "[::1]"]);
        let given = Security {
            allowed_hosts: vec!["swayid.lab.example".into()],
            ..Security::default()
        }
        .with_default_hosts("127.0.0.1".parse().unwrap());
        assert_eq!(given.allowed_hosts, ["swayid.lab.example"]);
    }
}
