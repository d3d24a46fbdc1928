//! What keeps the class's pages to their owners: the check of a POST's origin, the teacher's
//! token, the cookies, and the answer to a handler that panics.

use std::sync::Arc;

use axum::extract::{FromRequestParts, Request};
use axum::http::request::Parts;
use axum::http::{HeaderMap, Method, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::api::error;
use crate::app::AppState;
use crate::codes;

/// The cookie that remembers a phone's group.
pub const GROUP_COOKIE: &str = "hpl_group";

/// The cookie that holds the teacher's token.
pub const TEACHER_COOKIE: &str = "hpl_teacher";

/// A `Set-Cookie` value: `HttpOnly`, `SameSite=Strict`, for the whole site, for a year.
pub fn cookie(name: &str, value: &str) -> String {
    format!("{name}={value}; Path=/; HttpOnly; SameSite=Strict; Max-Age=31536000")
}

/// The value of cookie `name` in `headers`.
pub fn cookie_value<'a>(headers: &'a HeaderMap, name: &str) -> Option<&'a str> {
    headers
        .get_all(header::COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(';'))
        .filter_map(|pair| pair.trim().split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v)
}

/// Refuses a state-changing request sent by a page of another site: a POST whose `Origin`
/// names another host than the one it was sent to. Requests without `Origin` (scripts,
/// `curl`) pass: a browser always sends it on a POST.
pub async fn check_origin(request: Request, next: Next) -> Response {
    if request.method() != Method::GET && request.method() != Method::HEAD {
        let headers = request.headers();
        if let Some(origin) = headers.get(header::ORIGIN) {
            let host = headers.get(header::HOST).and_then(|h| h.to_str().ok());
            let origin_host = origin
                .to_str()
                .ok()
                .and_then(|o| o.split_once("://"))
                .map(|(_, rest)| rest.trim_end_matches('/'));
            if host.is_none() || origin_host != host {
                return error(
                    StatusCode::FORBIDDEN,
                    "this request comes from another site's page",
                );
            }
        }
    }
    next.run(request).await
}

/// The body limit's own 413 (a declared length over the limit, refused before the handler)
/// as the upload's JSON error.
pub async fn too_large_as_json(response: Response) -> Response {
    let is_json = response
        .headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|v| v.as_bytes().starts_with(b"application/json"));
    if response.status() == StatusCode::PAYLOAD_TOO_LARGE && !is_json {
        return crate::api::upload_error(
            StatusCode::PAYLOAD_TOO_LARGE,
            "too_large",
            format!(
                "the photo is larger than {} MB",
                crate::app::UPLOAD_LIMIT / (1024 * 1024)
            ),
        );
    }
    response
}

/// The answer to a handler that panicked: 500 with a JSON error, and the server goes on.
pub fn panic_response(_: Box<dyn std::any::Any + Send + 'static>) -> Response {
    error(
        StatusCode::INTERNAL_SERVER_ERROR,
        "the server failed on this request; it goes on serving",
    )
}

/// A request that carries the teacher's token: in the cookie, in `Authorization: Bearer`, or
/// as `?token=` (the link `hpl serve` prints).
#[derive(Debug, Clone, Copy)]
pub struct Teacher;

fn token_of(parts: &Parts) -> Option<String> {
    if let Some(t) = cookie_value(&parts.headers, TEACHER_COOKIE) {
        return Some(t.to_owned());
    }
    if let Some(bearer) = parts
        .headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer "))
    {
        return Some(bearer.trim().to_owned());
    }
    parts.uri.query().and_then(|q| {
        q.split('&')
            .filter_map(|pair| pair.split_once('='))
            .find(|(k, _)| *k == "token")
            .map(|(_, v)| v.to_owned())
    })
}

impl FromRequestParts<Arc<AppState>> for Teacher {
    type Rejection = Response;

    async fn from_request_parts(
        parts: &mut Parts,
        state: &Arc<AppState>,
    ) -> Result<Teacher, Response> {
        match token_of(parts) {
            Some(t) if codes::same_secret(&t, &state.token) => Ok(Teacher),
            _ => {
                let wants_html = parts.uri.path().starts_with("/teacher");
                if wants_html {
                    Err(
                        (StatusCode::UNAUTHORIZED, crate::pages::token_needed(state))
                            .into_response(),
                    )
                } else {
                    Err(error(
                        StatusCode::UNAUTHORIZED,
                        "the teacher's token is missing or wrong",
                    ))
                }
            }
        }
    }
}
