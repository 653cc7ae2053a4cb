//! The coordinator's HTTP API (axum): routing, authentication, errors.
//!
//! Every error is a JSON [`proto::api::ErrorBody`] with a machine-readable code; a
//! server fault is logged with its detail and answered with a generic 500. Bearer
//! tokens: the worker token opens the worker protocol and the read endpoints, the
//! admin token opens everything. Request bodies are limited (1 MiB JSON, 16 MiB
//! traces).

pub mod body;
pub mod campaigns;
pub mod cases;
pub mod compute;
pub mod leases;
pub mod openapi;
pub mod ops;
pub mod priority;
pub mod training;

use std::sync::Arc;
use std::time::Instant;

use axum::extract::rejection::{JsonRejection, QueryRejection};
use axum::extract::{DefaultBodyLimit, FromRequest, FromRequestParts, MatchedPath, Request, State};
use axum::http::{StatusCode, request::Parts};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use proto::api::ErrorBody;
use sha2::{Digest, Sha256};
use tokio::sync::{Notify, Semaphore};
use utoipa::OpenApi as _;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::config::{Config, JSON_BODY_LIMIT_BYTES};
use crate::metrics::Metrics;
use crate::store::{Store, StoreError};

/// Shared state of every handler.
#[derive(Debug, Clone)]
pub struct AppState {
    /// The store.
    pub store: Store,
    /// Configuration.
    pub config: Arc<Config>,
    /// Metrics.
    pub metrics: Arc<Metrics>,
    /// Woken when cases may have become available (long-polling leases wait on it).
    pub work_available: Arc<Notify>,
    /// One hydrodynamic solve at a time.
    pub hydro_permits: Arc<Semaphore>,
    /// The solves under way, each stoppable (a campaign cancelled).
    pub hydro_solves: Arc<crate::hydro::Solves>,
    /// Uploads validated at once (one per core).
    pub upload_permits: Arc<Semaphore>,
    /// Predictions, baselines and monitoring computed at once (one per core; see
    /// [`compute`]).
    pub compute_permits: Arc<Semaphore>,
    /// Large bodies being read at once (see [`body`]).
    pub body_reads: Arc<Semaphore>,
    /// Leases and heartbeats before uploads on the writer connection.
    pub writer_priority: Arc<priority::WriterPriority>,
    /// Training runs.
    pub training: Arc<crate::training::Runner>,
    /// SHA-256 of the worker token.
    pub worker_token_sha256: [u8; 32],
    /// SHA-256 of the admin token.
    pub admin_token_sha256: [u8; 32],
}

/// SHA-256 of a token.
pub fn token_hash(token: &str) -> [u8; 32] {
    Sha256::digest(token.as_bytes()).into()
}

/// An error answer.
#[derive(Debug)]
pub struct ApiError {
    status: StatusCode,
    body: ErrorBody,
}

impl ApiError {
    /// An error with `status`, machine code and reason.
    pub fn new(status: StatusCode, code: &str, reason: impl Into<String>) -> Self {
        Self {
            status,
            body: ErrorBody {
                error: code.to_owned(),
                reason: reason.into(),
                field: None,
            },
        }
    }

    /// 422 naming the field at fault.
    pub fn invalid_field(field: impl Into<String>, reason: impl Into<String>) -> Self {
        let mut e = Self::new(StatusCode::UNPROCESSABLE_ENTITY, "invalid_input", reason);
        e.body.field = Some(field.into());
        e
    }

    /// 404.
    pub fn not_found(what: &str) -> Self {
        Self::new(
            StatusCode::NOT_FOUND,
            "not_found",
            format!("{what} not found"),
        )
    }

    /// A server fault: the detail is logged, the client gets a generic answer.
    pub fn internal(detail: &dyn std::fmt::Display) -> Self {
        tracing::error!(error = %detail, "internal error");
        Self::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal",
            "internal server error (logged)",
        )
    }
}

impl From<StoreError> for ApiError {
    fn from(e: StoreError) -> Self {
        Self::internal(&e)
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.status, axum::Json(self.body)).into_response()
    }
}

/// JSON body extractor whose rejections are JSON errors (400 syntax, 415 content
/// type, 413 size, 422 shape).
#[derive(Debug)]
pub struct ApiJson<T>(pub T);

impl<S, T> FromRequest<S> for ApiJson<T>
where
    axum::Json<T>: FromRequest<S, Rejection = JsonRejection>,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        // The body is read once here and handed to axum's extractor (content type,
        // syntax, shape), then checked to be an object: serde reads a struct from a
        // JSON array too, and `[]` would be every field's default.
        let headers = req.headers().clone();
        let bytes = match axum::body::Bytes::from_request(req, state).await {
            Ok(b) => b,
            Err(r) => {
                let status = r.status();
                let code = if status == StatusCode::PAYLOAD_TOO_LARGE {
                    "body_too_large"
                } else {
                    "malformed_body"
                };
                return Err(ApiError::new(status, code, r.body_text()));
            }
        };
        let mut rebuilt = Request::new(axum::body::Body::from(bytes.clone()));
        *rebuilt.headers_mut() = headers;
        match axum::Json::<T>::from_request(rebuilt, state).await {
            Ok(axum::Json(v)) => json_object(&bytes).map(|()| Self(v)),
            Err(rejection) => {
                let status = rejection.status();
                let code = match status {
                    StatusCode::BAD_REQUEST => "malformed_json",
                    StatusCode::PAYLOAD_TOO_LARGE => "body_too_large",
                    StatusCode::UNSUPPORTED_MEDIA_TYPE => "unsupported_media_type",
                    _ => "invalid_input",
                };
                let text = rejection.body_text();
                let mut e = ApiError::new(status, code, text.clone());
                // serde's message starts with the path of the field at fault.
                if status == StatusCode::UNPROCESSABLE_ENTITY {
                    if let Some(rest) = text.split_once("target type: ").map(|p| p.1) {
                        if let Some((path, _)) = rest.split_once(": ") {
                            e.body.field = Some(path.to_owned());
                        }
                    }
                }
                Err(e)
            }
        }
    }
}

/// 422 unless `body` is a JSON object (the shape of every request body): serde
/// would read a struct from an array of its fields, and `[]` as every default.
///
/// # Errors
/// 422 naming `body`.
pub fn json_object(body: &[u8]) -> Result<(), ApiError> {
    match body.iter().find(|b| !b.is_ascii_whitespace()) {
        Some(b'{') => Ok(()),
        _ => Err(ApiError::invalid_field("body", "must be a JSON object")),
    }
}

/// Path-parameter extractor whose rejection is a JSON 400 naming the parameter's
/// problem (axum's own answers in plain text).
#[derive(Debug)]
pub struct ApiPath<T>(pub T);

impl<S, T> FromRequestParts<S> for ApiPath<T>
where
    axum::extract::Path<T>:
        FromRequestParts<S, Rejection = axum::extract::rejection::PathRejection>,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, ApiError> {
        match axum::extract::Path::<T>::from_request_parts(parts, state).await {
            Ok(axum::extract::Path(v)) => Ok(Self(v)),
            Err(r) => Err(ApiError::new(
                StatusCode::BAD_REQUEST,
                "bad_path",
                r.body_text(),
            )),
        }
    }
}

/// Maps a query-string rejection to a JSON 400.
pub fn query_rejection(r: &QueryRejection) -> ApiError {
    ApiError::new(StatusCode::BAD_REQUEST, "bad_query", r.body_text())
}

/// Who a request authenticated as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The dashboard's session cookie, without a bearer header: the read endpoints
    /// and predictions, nothing of the worker protocol and nothing admin.
    Viewer,
    /// The worker token.
    Worker,
    /// The admin token.
    Admin,
}

/// Name of the dashboard's session cookie (it holds a token; read access only).
pub const SESSION_COOKIE: &str = "moorfarm_token";

/// The role of `token`, if it is one of the two.
pub fn role_of_token(token: &str, state: &AppState) -> Option<Role> {
    let h = token_hash(token.trim());
    // Comparing fixed-size digests: no early exit leaks the token's prefix.
    let eq =
        |a: &[u8; 32], b: &[u8; 32]| a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0;
    if eq(&h, &state.admin_token_sha256) {
        Some(Role::Admin)
    } else if eq(&h, &state.worker_token_sha256) {
        Some(Role::Worker)
    } else {
        None
    }
}

/// The token of the dashboard's session cookie, if any.
pub fn session_token(parts: &Parts) -> Option<&str> {
    parts
        .headers
        .get_all(axum::http::header::COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(';'))
        .filter_map(|kv| kv.trim().split_once('='))
        .find(|(k, _)| *k == SESSION_COOKIE)
        .map(|(_, v)| v)
}

/// The credentials of an `Authorization` header: `Some(Ok(token))` for the `Bearer`
/// scheme (matched case-insensitively, RFC 7235 §2.1), `Some(Err(()))` for another
/// scheme or an unreadable header, `None` without the header.
pub fn bearer_token(parts: &Parts) -> Option<Result<&str, ()>> {
    let header = parts.headers.get(axum::http::header::AUTHORIZATION)?;
    let parsed = header.to_str().ok().and_then(|h| {
        let (scheme, token) = h.trim_start().split_once(' ')?;
        scheme
            .eq_ignore_ascii_case("bearer")
            .then_some(token.trim())
    });
    Some(parsed.ok_or(()))
}

/// Whether a cookie-authenticated request that changes something comes from the
/// dashboard's own pages: its `Origin` (or, without one, its `Referer`) names this
/// host. Browsers send `Origin` on every POST, same-origin included; a form posted
/// from another site — or from another port of this host, which `SameSite` counts
/// as the same site — names that other origin and is refused.
fn same_origin(parts: &Parts) -> bool {
    use axum::http::header::{HOST, ORIGIN, REFERER};
    let Some(host) = parts.headers.get(HOST).and_then(|v| v.to_str().ok()) else {
        return false;
    };
    let source = parts
        .headers
        .get(ORIGIN)
        .or_else(|| parts.headers.get(REFERER))
        .and_then(|v| v.to_str().ok());
    let Some(source) = source else {
        return false;
    };
    let authority = source
        .strip_prefix("http://")
        .or_else(|| source.strip_prefix("https://"))
        .map(|rest| rest.split('/').next().unwrap_or(""));
    authority.is_some_and(|a| a.eq_ignore_ascii_case(host))
}

/// The bearer token's role; without an `Authorization` header, [`Role::Viewer`] for a
/// valid session cookie (which a browser sends on its own, so it never opens the
/// worker protocol or an admin endpoint), and only from this host's own pages for
/// anything but a read.
fn role_of(parts: &Parts, state: &AppState) -> Result<Role, ApiError> {
    let unauthorized = || {
        ApiError::new(
            StatusCode::UNAUTHORIZED,
            "unauthorized",
            "missing or wrong bearer token",
        )
    };
    match bearer_token(parts) {
        Some(Ok(token)) => role_of_token(token, state).ok_or_else(unauthorized),
        Some(Err(())) => Err(unauthorized()),
        None => {
            session_token(parts)
                .and_then(|t| role_of_token(t, state))
                .ok_or_else(unauthorized)?;
            let read = matches!(
                parts.method,
                axum::http::Method::GET | axum::http::Method::HEAD
            );
            if read || same_origin(parts) {
                Ok(Role::Viewer)
            } else {
                Err(ApiError::new(
                    StatusCode::FORBIDDEN,
                    "cross_origin",
                    "a request authenticated by the dashboard cookie must come from the dashboard's own pages (Origin)",
                ))
            }
        }
    }
}

/// Any valid credential: a token, or the dashboard cookie (read endpoints,
/// predictions).
#[derive(Debug, Clone, Copy)]
pub struct AnyToken;

impl FromRequestParts<AppState> for AnyToken {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, ApiError> {
        role_of(parts, state).map(|_| Self)
    }
}

/// The worker or admin token as a bearer header (the worker protocol).
#[derive(Debug, Clone, Copy)]
pub struct WorkerToken;

impl FromRequestParts<AppState> for WorkerToken {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, ApiError> {
        match role_of(parts, state)? {
            Role::Worker | Role::Admin => Ok(Self),
            Role::Viewer => Err(ApiError::new(
                StatusCode::FORBIDDEN,
                "forbidden",
                "the worker protocol needs the worker token as a bearer header",
            )),
        }
    }
}

/// The admin token only.
#[derive(Debug, Clone, Copy)]
pub struct AdminToken;

impl FromRequestParts<AppState> for AdminToken {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, ApiError> {
        match role_of(parts, state)? {
            Role::Admin => Ok(Self),
            Role::Worker | Role::Viewer => Err(ApiError::new(
                StatusCode::FORBIDDEN,
                "forbidden",
                "this endpoint needs the admin token",
            )),
        }
    }
}

/// The method as a metrics label: the standard ones by name, anything else as
/// `other`, so that made-up methods cannot add label sets without bound.
fn method_label(method: &axum::http::Method) -> &'static str {
    use axum::http::Method;
    match *method {
        Method::GET => "GET",
        Method::POST => "POST",
        Method::PUT => "PUT",
        Method::DELETE => "DELETE",
        Method::HEAD => "HEAD",
        Method::OPTIONS => "OPTIONS",
        Method::PATCH => "PATCH",
        Method::TRACE => "TRACE",
        Method::CONNECT => "CONNECT",
        _ => "other",
    }
}

/// Records the latency of every request by its route pattern.
pub(crate) async fn observe(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let method = method_label(req.method());
    // The route pattern (a fixed set); requests that match none share one label.
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map_or_else(|| "unmatched".to_owned(), |p| p.as_str().to_owned());
    let start = Instant::now();
    let response = next.run(req).await;
    state.metrics.observe(
        method,
        &route,
        response.status().as_u16(),
        start.elapsed().as_secs_f64(),
    );
    response
}

pub(crate) async fn fallback() -> ApiError {
    ApiError::new(StatusCode::NOT_FOUND, "not_found", "no such endpoint")
}

/// The API's routes with their OpenAPI description, each from its handler's
/// `#[utoipa::path]` (see [`openapi`]). Trace uploads and predictions read their
/// bodies themselves, with their own limit; every other body is limited to
/// [`JSON_BODY_LIMIT_BYTES`].
pub fn routes() -> OpenApiRouter<AppState> {
    let uploads = OpenApiRouter::new()
        .routes(routes!(leases::upload))
        .routes(routes!(training::predict))
        .routes(routes!(training::monitor))
        .routes(routes!(training::baseline))
        .layer(DefaultBodyLimit::disable());
    let json = OpenApiRouter::new()
        .routes(routes!(ops::healthz))
        .routes(routes!(ops::metrics))
        .routes(routes!(ops::openapi))
        .routes(routes!(campaigns::create, campaigns::list))
        .routes(routes!(campaigns::show, campaigns::delete))
        .routes(routes!(campaigns::cancel))
        .routes(routes!(campaigns::hydro))
        .routes(routes!(cases::list))
        .routes(routes!(cases::show))
        .routes(routes!(cases::trace))
        .routes(routes!(leases::register))
        .routes(routes!(leases::lease))
        .routes(routes!(leases::heartbeat))
        .routes(routes!(leases::failure))
        .routes(routes!(leases::release))
        .routes(routes!(training::start, training::list))
        .routes(routes!(training::show))
        .routes(routes!(training::history))
        .routes(routes!(training::predictions))
        .routes(routes!(training::cancel))
        .layer(DefaultBodyLimit::max(JSON_BODY_LIMIT_BYTES));
    OpenApiRouter::with_openapi(openapi::ApiDoc::openapi())
        .merge(uploads)
        .merge(json)
}
