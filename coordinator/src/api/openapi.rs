//! The OpenAPI 3.1 description of every endpoint, its schemas generated from the wire
//! types of `proto::api` (schemars).

use proto::api::{
    CampaignCreated, CampaignInfo, CampaignSpec, CaseInfo, CasePage, ErrorBody, FailureReport,
    HydroPayload, LeaseExtended, LeaseGrant, LeaseRequest, RegisterWorker, UploadAccepted,
    WorkerRegistered,
};
use schemars::{JsonSchema, SchemaGenerator};
use serde_json::{Value, json};

/// One operation: method, path, summary, auth, request schema, success status and
/// response schema.
struct Op {
    method: &'static str,
    path: &'static str,
    summary: &'static str,
    auth: Option<&'static str>,
    request: Option<&'static str>,
    status: &'static str,
    response: Option<&'static str>,
}

fn add<T: JsonSchema>(generator: &mut SchemaGenerator) {
    let _ = generator.subschema_for::<T>();
}

/// The document.
pub fn document() -> Value {
    let mut generator = schemars::generate::SchemaSettings::draft2020_12()
        .with(|s| s.definitions_path = "/components/schemas".into())
        .into_generator();
    add::<CampaignSpec>(&mut generator);
    add::<CampaignCreated>(&mut generator);
    add::<CampaignInfo>(&mut generator);
    add::<CaseInfo>(&mut generator);
    add::<CasePage>(&mut generator);
    add::<ErrorBody>(&mut generator);
    add::<RegisterWorker>(&mut generator);
    add::<WorkerRegistered>(&mut generator);
    add::<LeaseRequest>(&mut generator);
    add::<LeaseGrant>(&mut generator);
    add::<LeaseExtended>(&mut generator);
    add::<FailureReport>(&mut generator);
    add::<UploadAccepted>(&mut generator);
    add::<HydroPayload>(&mut generator);
    add::<proto::Trace>(&mut generator);
    let schemas = generator.take_definitions(true);
    let ops = [
        Op {
            method: "get",
            path: "/healthz",
            summary: "Liveness: the database answers",
            auth: None,
            request: None,
            status: "200",
            response: None,
        },
        Op {
            method: "get",
            path: "/metrics",
            summary: "Prometheus metrics (text format)",
            auth: None,
            request: None,
            status: "200",
            response: None,
        },
        Op {
            method: "get",
            path: "/openapi.json",
            summary: "This document",
            auth: None,
            request: None,
            status: "200",
            response: None,
        },
        Op {
            method: "post",
            path: "/v1/campaigns",
            summary: "Create a campaign and all its cases (422 names the field at fault)",
            auth: Some("admin"),
            request: Some("CampaignSpec"),
            status: "201",
            response: Some("CampaignCreated"),
        },
        Op {
            method: "get",
            path: "/v1/campaigns",
            summary: "All campaigns with progress",
            auth: Some("worker"),
            request: None,
            status: "200",
            response: None,
        },
        Op {
            method: "get",
            path: "/v1/campaigns/{id}",
            summary: "One campaign: counts by status, throughput, ETA",
            auth: Some("worker"),
            request: None,
            status: "200",
            response: Some("CampaignInfo"),
        },
        Op {
            method: "get",
            path: "/v1/campaigns/{id}/hydro",
            summary: "The campaign's hydrodynamic database (409 while solving)",
            auth: Some("worker"),
            request: None,
            status: "200",
            response: Some("HydroPayload"),
        },
        Op {
            method: "get",
            path: "/v1/cases",
            summary: "Cases, paginated: ?campaign=&status=&kind=grid|lhs&limit=&after=",
            auth: Some("worker"),
            request: None,
            status: "200",
            response: Some("CasePage"),
        },
        Op {
            method: "get",
            path: "/v1/cases/{id}",
            summary: "One case: status, attempts, worker, timings, failure reasons",
            auth: Some("worker"),
            request: None,
            status: "200",
            response: Some("CaseInfo"),
        },
        Op {
            method: "get",
            path: "/v1/cases/{id}/trace",
            summary: "The stored trace: binary (application/x-moorfarm-trace) by default, ?format=packed (application/x-moorfarm-trace-lz4, lossless, ≈ 1.8× smaller)|csv|json",
            auth: Some("worker"),
            request: None,
            status: "200",
            response: Some("Trace"),
        },
        Op {
            method: "post",
            path: "/v1/workers",
            summary: "Register a worker",
            auth: Some("worker"),
            request: Some("RegisterWorker"),
            status: "201",
            response: Some("WorkerRegistered"),
        },
        Op {
            method: "post",
            path: "/v1/leases",
            summary: "Lease the next queued case (long-poll; 204 when none)",
            auth: Some("worker"),
            request: Some("LeaseRequest"),
            status: "200",
            response: Some("LeaseGrant"),
        },
        Op {
            method: "post",
            path: "/v1/leases/{token}/heartbeat",
            summary: "Extend a lease (409 when it is no longer held)",
            auth: Some("worker"),
            request: None,
            status: "200",
            response: Some("LeaseExtended"),
        },
        Op {
            method: "put",
            path: "/v1/leases/{token}/trace",
            summary: "Upload the binary trace of a held lease (201; 200 duplicate; 409 stale; 422 invalid)",
            auth: Some("worker"),
            request: None,
            status: "201",
            response: Some("UploadAccepted"),
        },
        Op {
            method: "post",
            path: "/v1/leases/{token}/failure",
            summary: "Report a failed simulation with its reason",
            auth: Some("worker"),
            request: Some("FailureReport"),
            status: "200",
            response: None,
        },
        Op {
            method: "post",
            path: "/v1/campaigns/{id}/training-runs",
            summary: "Start a training run (body: config, validation_fraction, allow_incomplete, cross_validation_folds, concurrent_folds, cross_validation_epochs; 409 while the dataset is incomplete)",
            auth: Some("admin"),
            request: None,
            status: "201",
            response: None,
        },
        Op {
            method: "get",
            path: "/v1/campaigns/{id}/training-runs",
            summary: "The campaign's training runs, newest first",
            auth: Some("worker"),
            request: None,
            status: "200",
            response: None,
        },
        Op {
            method: "get",
            path: "/v1/training-runs/{id}",
            summary: "A training run: status, phase, epoch, losses so far, metrics (validation, LHS test, cross-validation) when done",
            auth: Some("worker"),
            request: None,
            status: "200",
            response: None,
        },
        Op {
            method: "get",
            path: "/v1/training-runs/{id}/history",
            summary: "Training and validation loss per epoch",
            auth: Some("worker"),
            request: None,
            status: "200",
            response: None,
        },
        Op {
            method: "get",
            path: "/v1/training-runs/{id}/predictions",
            summary: "Predicted against actual reductions on the LHS cases (409 until done)",
            auth: Some("worker"),
            request: None,
            status: "200",
            response: None,
        },
        Op {
            method: "post",
            path: "/v1/training-runs/{id}/cancel",
            summary: "Stop a running training run after its epoch",
            auth: Some("admin"),
            request: None,
            status: "202",
            response: None,
        },
        Op {
            method: "post",
            path: "/v1/models/{id}/predict",
            summary: "The three stiffness reductions of a 9 × N trace (binary upload format or JSON Trace; 422 for a wrong shape or non-finite values)",
            auth: Some("worker"),
            request: Some("Trace"),
            status: "200",
            response: None,
        },
        Op {
            method: "post",
            path: "/v1/leases/{token}/release",
            summary: "Give a lease back without counting the attempt",
            auth: Some("worker"),
            request: None,
            status: "204",
            response: None,
        },
    ];
    let mut paths = serde_json::Map::new();
    for op in ops {
        let reference = |name: &str| json!({ "$ref": format!("#/components/schemas/{name}") });
        let mut o = json!({
            "summary": op.summary,
            "responses": {
                op.status: { "description": "success" },
                "default": {
                    "description": "error",
                    "content": { "application/json": { "schema": reference("ErrorBody") } }
                }
            }
        });
        if let Some(r) = op.response {
            o["responses"][op.status]["content"] =
                json!({ "application/json": { "schema": reference(r) } });
        }
        if let Some(r) = op.request {
            o["requestBody"] = json!({
                "required": true,
                "content": { "application/json": { "schema": reference(r) } }
            });
        }
        if op.path.ends_with("/trace") && op.method == "put" {
            o["requestBody"] = json!({
                "required": true,
                "content": {
                    "application/x-moorfarm-trace": { "schema": { "type": "string", "format": "binary" } },
                    "application/x-moorfarm-trace-lz4": { "schema": { "type": "string", "format": "binary" } }
                }
            });
        }
        if let Some(role) = op.auth {
            o["security"] = json!([{ "bearer": [] }]);
            o["description"] = json!(format!("Bearer token: {role} (or admin)."));
        }
        let entry = paths.entry(op.path.to_owned()).or_insert_with(|| json!({}));
        entry[op.method] = o;
    }
    json!({
        "openapi": "3.1.0",
        "info": {
            "title": "moorfarm coordinator",
            "version": env!("CARGO_PKG_VERSION"),
            "description": "Campaigns of mooring-damage cases, leased to workers, traces stored and served."
        },
        "paths": paths,
        "components": {
            "schemas": schemas,
            "securitySchemes": { "bearer": { "type": "http", "scheme": "bearer" } }
        }
    })
}
