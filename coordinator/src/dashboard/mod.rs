//! The web dashboard served at `/`: plain server-rendered HTML pages over the store,
//! enlivened by one vendored script (`assets/chart.js`: canvas charts, live progress,
//! trace viewer, training curves, predict form) — no CDN, it works offline.
//!
//! Sign-in: the worker (or admin) token, given once in a form or as `/?token=…`, is
//! kept in an HttpOnly, SameSite=Strict cookie. The cookie grants what the pages use
//! — the read endpoints and predictions — and nothing of the worker protocol or the
//! admin endpoints, which need the bearer header; a cookie-authenticated POST must
//! carry this host's `Origin` (see `api::role_of`).

mod pages;

use axum::Router;
use axum::extract::{FromRequestParts, Path, Query, State};
use axum::http::request::Parts;
use axum::http::{StatusCode, header};
use axum::response::{Html, IntoResponse, Redirect, Response};
use axum::routing::get;
use proto::CaseKind;
use proto::api::CaseStatus;

use crate::api::{AppState, SESSION_COOKIE, bearer_token, role_of_token, session_token};
use crate::store::CaseFilter;

/// The vendored chart script.
const CHART_JS: &str = include_str!("../../assets/chart.js");
/// Cases per page of the case table.
const PAGE_CASES: u32 = 100;

/// The dashboard's routes.
pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/", get(index).post(login))
        .route("/assets/chart.js", get(chart_js))
        .route("/campaigns/{id}", get(campaign))
        .route("/cases/{id}", get(case))
        .route("/training-runs/{id}", get(training_run))
        .route("/reports/{id}", get(report))
}

/// A signed-in browser (session cookie or bearer header); otherwise a redirect to the
/// sign-in page.
struct Viewer;

impl FromRequestParts<AppState> for Viewer {
    type Rejection = Response;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, Response> {
        let bearer = bearer_token(parts).and_then(Result::ok);
        match bearer.or_else(|| session_token(parts)) {
            Some(t) if role_of_token(t, state).is_some() => Ok(Self),
            _ => Err(Redirect::to("/").into_response()),
        }
    }
}

fn page_error(e: impl std::fmt::Display) -> Response {
    tracing::error!(error = %e, "dashboard page");
    (
        StatusCode::INTERNAL_SERVER_ERROR,
        Html(pages::layout("error", "<p>internal error (logged)</p>")),
    )
        .into_response()
}

fn not_found(what: &str) -> Response {
    (
        StatusCode::NOT_FOUND,
        Html(pages::layout(
            "not found",
            &format!("<p>{what} not found</p>"),
        )),
    )
        .into_response()
}

/// A token that may go into the cookie: one of the two, and cookie-safe characters.
fn valid_session_token(t: &str, state: &AppState) -> bool {
    role_of_token(t, state).is_some()
        && t.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
}

fn with_session(token: &str) -> Response {
    let cookie = format!("{SESSION_COOKIE}={token}; HttpOnly; SameSite=Strict; Path=/");
    ([(header::SET_COOKIE, cookie)], Redirect::to("/")).into_response()
}

#[derive(serde::Deserialize)]
struct TokenQuery {
    token: Option<String>,
}

/// `GET /`: the campaign list, or the sign-in form; `/?token=…` signs in.
async fn index(
    State(state): State<AppState>,
    Query(q): Query<TokenQuery>,
    parts: Parts,
) -> Response {
    if let Some(t) = q.token.as_deref() {
        if valid_session_token(t, &state) {
            return with_session(t);
        }
        return (
            StatusCode::UNAUTHORIZED,
            Html(pages::login(Some("wrong token"))),
        )
            .into_response();
    }
    let signed_in = session_token(&parts).is_some_and(|t| role_of_token(t, &state).is_some());
    if !signed_in {
        return Html(pages::login(None)).into_response();
    }
    match state.store.campaigns().await {
        Ok(list) => Html(pages::campaigns(&list)).into_response(),
        Err(e) => page_error(e),
    }
}

#[derive(serde::Deserialize)]
struct LoginForm {
    token: String,
}

/// `POST /`: the sign-in form.
async fn login(State(state): State<AppState>, axum::Form(f): axum::Form<LoginForm>) -> Response {
    let t = f.token.trim();
    if valid_session_token(t, &state) {
        with_session(t)
    } else {
        (
            StatusCode::UNAUTHORIZED,
            Html(pages::login(Some("wrong token"))),
        )
            .into_response()
    }
}

async fn chart_js() -> Response {
    (
        [(header::CONTENT_TYPE, "text/javascript; charset=utf-8")],
        CHART_JS,
    )
        .into_response()
}

/// Case-table filters of the campaign page.
#[derive(Debug, Default, serde::Deserialize)]
pub struct CaseQuery {
    /// Status filter.
    pub status: Option<String>,
    /// Kind filter.
    pub kind: Option<String>,
    /// Page start (cases with a larger id).
    pub after: Option<i64>,
}

async fn campaign(
    State(state): State<AppState>,
    _v: Viewer,
    Path(id): Path<i64>,
    Query(q): Query<CaseQuery>,
) -> Response {
    let info = match state.store.campaign(id).await {
        Ok(Some(i)) => i,
        Ok(None) => return not_found("campaign"),
        Err(e) => return page_error(e),
    };
    let filter = CaseFilter {
        campaign: Some(id),
        status: q.status.as_deref().and_then(CaseStatus::parse),
        kind: match q.kind.as_deref() {
            Some("grid") => Some(CaseKind::Grid),
            Some("lhs") => Some(CaseKind::Lhs),
            _ => None,
        },
        limit: PAGE_CASES,
        after: q.after,
    };
    let page = match state.store.cases(&filter).await {
        Ok(p) => p,
        Err(e) => return page_error(e),
    };
    let mut runs = Vec::new();
    match state.store.training_runs_of(id).await {
        Ok(ids) => {
            for r in ids {
                if let Ok(Some(run)) = state.store.training_run(r).await {
                    runs.push(run);
                }
            }
        }
        Err(e) => return page_error(e),
    }
    Html(pages::campaign(&info, &page, &q, &runs)).into_response()
}

async fn case(State(state): State<AppState>, _v: Viewer, Path(id): Path<i64>) -> Response {
    match state.store.case(id).await {
        Ok(Some(c)) => Html(pages::case(&c)).into_response(),
        Ok(None) => not_found("case"),
        Err(e) => page_error(e),
    }
}

async fn training_run(State(state): State<AppState>, _v: Viewer, Path(id): Path<i64>) -> Response {
    match state.store.training_run(id).await {
        Ok(Some(r)) => Html(pages::training_run(&r)).into_response(),
        Ok(None) => not_found("training run"),
        Err(e) => page_error(e),
    }
}

/// `GET /reports/{run}`: the report of a finished run, rendered from the store.
async fn report(State(state): State<AppState>, _v: Viewer, Path(id): Path<i64>) -> Response {
    let run = match state.store.training_run(id).await {
        Ok(Some(r)) => r,
        Ok(None) => return not_found("training run"),
        Err(e) => return page_error(e),
    };
    if run.status != proto::training::TrainingStatus::Done {
        return not_found("finished training run");
    }
    match crate::report::build(&state.store, run.campaign_id, id).await {
        Ok(r) => Html(crate::report::doc::html(&r.title, &r.blocks)).into_response(),
        Err(e) => page_error(format!("{e:#}")),
    }
}
