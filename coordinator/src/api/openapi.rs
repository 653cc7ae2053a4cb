//! The OpenAPI 3.1 document, generated from the handlers (utoipa).
//!
//! Every handler carries its own `#[utoipa::path]`: parameters, request body, and each
//! status it can answer with its media type and schema, errors included; the router
//! is assembled from those handlers (`utoipa_axum::routes!`), so a route cannot exist
//! without its description, nor be described at another path. Schemas come from the
//! wire types themselves (`proto::api`, the training request and run), with the same
//! bounds the handlers enforce; checks across fields (a trace that must fit the upload
//! limit, a duration of at least one step) are stated in the descriptions and answered
//! with 422.
//!
//! The named error responses below are shared by the operations: every error is a JSON
//! [`ErrorBody`].

use proto::api::ErrorBody;
use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
use utoipa::openapi::{ContentBuilder, RefOr, Response, ResponseBuilder};
use utoipa::{Modify, OpenApi, ToSchema};

/// An error response: JSON [`ErrorBody`].
fn error(description: &str) -> RefOr<Response> {
    ResponseBuilder::new()
        .description(description)
        .content(
            "application/json",
            ContentBuilder::new()
                .schema(Some(utoipa::openapi::Ref::from_schema_name(
                    ErrorBody::name(),
                )))
                .build(),
        )
        .build()
        .into()
}

macro_rules! error_response {
    ($name:ident, $description:literal) => {
        #[doc = $description]
        #[derive(Debug)]
        pub struct $name;

        impl<'s> utoipa::ToResponse<'s> for $name {
            fn response() -> (&'s str, RefOr<Response>) {
                (stringify!($name), error($description))
            }
        }
    };
}

error_response!(
    BadRequest,
    "Malformed request: JSON that does not parse, a path parameter or query string of the wrong type, a body the client broke off"
);
error_response!(Unauthorized, "Missing or wrong bearer token");
error_response!(
    Forbidden,
    "The credential does not open this operation (the worker token on an admin operation, the dashboard cookie on the worker protocol, a cookie-authenticated POST from another origin)"
);
error_response!(NotFound, "No such resource");
error_response!(
    RequestTimeout,
    "The request body did not arrive within the body timeout"
);
error_response!(PayloadTooLarge, "The body is over the operation's limit");
error_response!(
    UnsupportedMediaType,
    "A JSON body without `Content-Type: application/json`"
);
error_response!(
    Unprocessable,
    "Well-formed but invalid input: `field` names what is at fault"
);

/// A set of the named error responses, for an operation's `responses(...)`.
macro_rules! error_group {
    ($name:ident, $description:literal, [$($status:literal => $response:ident),* $(,)?]) => {
        #[doc = $description]
        #[derive(Debug)]
        pub struct $name;

        impl utoipa::IntoResponses for $name {
            fn responses() -> std::collections::BTreeMap<String, RefOr<Response>> {
                [$((
                    $status.to_string(),
                    RefOr::Ref(utoipa::openapi::Ref::from_response_name(stringify!($response))),
                )),*]
                .into_iter()
                .collect()
            }
        }
    };
}

error_group!(CredentialErrors, "401 and 403: the errors of an operation that needs a given credential", [
    401 => Unauthorized,
    403 => Forbidden,
]);
error_group!(JsonBodyErrors, "The errors of reading and checking a JSON body", [
    400 => BadRequest,
    413 => PayloadTooLarge,
    415 => UnsupportedMediaType,
    422 => Unprocessable,
]);
error_group!(TraceBodyErrors, "The errors of reading a trace body (binary, packed or JSON)", [
    408 => RequestTimeout,
    413 => PayloadTooLarge,
    422 => Unprocessable,
]);
error_group!(ByIdErrors, "The errors of reading one resource by its id", [
    400 => BadRequest,
    401 => Unauthorized,
    404 => NotFound,
]);

/// A body of bytes (a trace in the binary layout or its packed form).
#[derive(Debug)]
pub struct Binary;

impl utoipa::PartialSchema for Binary {
    fn schema() -> RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::{KnownFormat, ObjectBuilder, SchemaFormat, Type};
        ObjectBuilder::new()
            .schema_type(Type::String)
            .format(Some(SchemaFormat::KnownFormat(KnownFormat::Binary)))
            .into()
    }
}

impl ToSchema for Binary {}

/// The bearer scheme every authenticated operation uses.
struct BearerScheme;

impl Modify for BearerScheme {
    fn modify(&self, api: &mut utoipa::openapi::OpenApi) {
        let components = api.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            "bearer",
            SecurityScheme::Http(
                HttpBuilder::new()
                    .scheme(HttpAuthScheme::Bearer)
                    .description(Some(
                        "The worker token (worker protocol and reads) or the admin token (everything)",
                    ))
                    .build(),
            ),
        );
    }
}

/// The document's frame: info, shared responses and schemas, the security scheme. The
/// paths are added by the router (`api::routes`).
#[derive(OpenApi)]
#[openapi(
    info(
        title = "moorfarm coordinator",
        description = "Campaigns of mooring-failure simulations, the worker protocol that runs them, and the CNN trained on their traces."
    ),
    components(
        schemas(ErrorBody, super::cases::TraceFormat),
        responses(
            BadRequest,
            Unauthorized,
            Forbidden,
            NotFound,
            RequestTimeout,
            PayloadTooLarge,
            UnsupportedMediaType,
            Unprocessable
        )
    ),
    modifiers(&BearerScheme)
)]
pub struct ApiDoc;

/// The document as JSON text, made once from the router.
pub fn document() -> &'static str {
    static DOCUMENT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    DOCUMENT.get_or_init(|| {
        let (_, api) = super::routes().split_for_parts();
        api.to_json()
            .unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    })
}
