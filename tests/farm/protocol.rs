//! The worker protocol driven by hand: stale leases, idempotent uploads, and every
//! kind of bad request answered with the right 4xx, a JSON reason and nothing stored.

use std::time::Duration;

use proto::api::CaseStatus;

use super::*;

async fn put(url: &str, token: &str, auth: &str, body: Vec<u8>) -> reqwest::Response {
    http()
        .put(format!("{url}/v1/leases/{token}/trace"))
        .bearer_auth(auth)
        .header("content-type", proto::trace::BINARY_MIME)
        .body(body)
        .send()
        .await
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stale_leases_bad_traces_and_bad_requests_are_refused_and_change_nothing() {
    let scratch = Scratch::new("protocol");
    let c = Coordinator::start(&scratch.0, 0, 2);
    let url = c.url.clone();
    let id = create_campaign(&url, &small_spec(2, 0, 1.0)).await;
    let samples = 21;
    let worker = register(&url).await;

    // Wrong or missing token: 401 with a JSON reason; a worker token cannot create.
    let r = http()
        .get(format!("{url}/v1/campaigns"))
        .send()
        .await
        .unwrap();
    assert_eq!(error_of(r, 401).await.error, "unauthorized");
    let r = http()
        .get(format!("{url}/v1/campaigns"))
        .bearer_auth("wrong")
        .send()
        .await
        .unwrap();
    error_of(r, 401).await;
    let r = http()
        .post(format!("{url}/v1/campaigns"))
        .bearer_auth(WORKER_TOKEN)
        .json(&small_spec(2, 0, 1.0))
        .send()
        .await
        .unwrap();
    error_of(r, 403).await;
    // Malformed JSON and an invalid spec: 400 / 422 naming the field; nothing created.
    let r = http()
        .post(format!("{url}/v1/campaigns"))
        .bearer_auth(ADMIN_TOKEN)
        .header("content-type", "application/json")
        .body("{\"settings\": ")
        .send()
        .await
        .unwrap();
    assert_eq!(error_of(r, 400).await.error, "malformed_json");
    let r = http()
        .post(format!("{url}/v1/campaigns"))
        .bearer_auth(ADMIN_TOKEN)
        .json(&serde_json::json!({"sea_state": {"hs_m": -3.0}}))
        .send()
        .await
        .unwrap();
    assert_eq!(
        error_of(r, 422).await.field.as_deref(),
        Some("sea_state.hs_m")
    );
    let mut bad_model = small_spec(2, 0, 1.0);
    bad_model.model.as_mut().unwrap().parts[0].mass_kg = -5.0;
    let r = http()
        .post(format!("{url}/v1/campaigns"))
        .bearer_auth(ADMIN_TOKEN)
        .json(&bad_model)
        .send()
        .await
        .unwrap();
    assert_eq!(
        error_of(r, 422).await.field.as_deref(),
        Some("model.parts[0].mass_kg")
    );
    // A model of the wrong shape is refused by the typed body, naming the field.
    let mut wrong_shape = serde_json::to_value(small_spec(2, 0, 1.0)).unwrap();
    wrong_shape["model"]["mooring"]["lines"][0]["length_m"] = serde_json::json!("long");
    let r = http()
        .post(format!("{url}/v1/campaigns"))
        .bearer_auth(ADMIN_TOKEN)
        .json(&wrong_shape)
        .send()
        .await
        .unwrap();
    assert_eq!(
        error_of(r, 422).await.field.as_deref(),
        Some("model.mooring.lines[0].length_m")
    );
    let all: Vec<serde_json::Value> = http()
        .get(format!("{url}/v1/campaigns"))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(all.len(), 1);

    // A lease, then bad uploads: wrong shape, NaN, corrupted bytes, oversized body,
    // wrong token — each refused, the case still leased and without a trace.
    let first = lease(&url, &worker).await;
    let r = put(
        &url,
        &first.token,
        WORKER_TOKEN,
        trace_of(samples - 1, 1.0).to_bytes(),
    )
    .await;
    assert!(error_of(r, 422).await.reason.contains("shape"));
    let mut nan = trace_of(samples, 1.0);
    nan.channels[4][7] = f32::NAN;
    let r = put(&url, &first.token, WORKER_TOKEN, nan.to_bytes()).await;
    assert!(error_of(r, 422).await.reason.contains("not finite"));
    let mut corrupt = trace_of(samples, 1.0).to_bytes();
    corrupt[40] ^= 0xff;
    let r = put(&url, &first.token, WORKER_TOKEN, corrupt).await;
    assert!(error_of(r, 422).await.reason.contains("checksum"));
    let r = put(&url, &first.token, WORKER_TOKEN, vec![0u8; 17 << 20]).await;
    error_of(r, 413).await;
    // The packed form (what workers send) is checked the same way once unpacked, and
    // a damaged or oversized packed body is refused before anything is stored.
    let packed_nan = proto::packed::pack(&nan.to_bytes()).unwrap();
    let r = put(&url, &first.token, WORKER_TOKEN, packed_nan.clone()).await;
    assert!(error_of(r, 422).await.reason.contains("not finite"));
    let mut cut = packed_nan.clone();
    cut.truncate(cut.len() / 2);
    let r = put(&url, &first.token, WORKER_TOKEN, cut).await;
    assert!(error_of(r, 422).await.reason.contains("corrupt"));
    let mut bomb = packed_nan;
    bomb[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    let r = put(&url, &first.token, WORKER_TOKEN, bomb).await;
    assert!(error_of(r, 422).await.reason.contains("more than"));
    let r = put(
        &url,
        &first.token,
        "wrong",
        trace_of(samples, 1.0).to_bytes(),
    )
    .await;
    error_of(r, 401).await;
    let case = case_info(&url, first.case_id).await;
    assert_eq!(case.status, CaseStatus::Leased);
    let r = http()
        .get(format!("{url}/v1/cases/{}/trace", first.case_id))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap();
    error_of(r, 404).await;

    // Let the first lease expire (2 s TTL): its heartbeat and upload are now 409, and
    // the case goes to the next lease.
    tokio::time::sleep(Duration::from_millis(3000)).await;
    let r = http()
        .post(format!("{url}/v1/leases/{}/heartbeat", first.token))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap();
    assert_eq!(error_of(r, 409).await.error, "stale_lease");
    let second = lease(&url, &worker).await;
    assert_eq!(second.case_id, first.case_id);
    let good = trace_of(samples, 2.0).to_bytes();
    let r = put(&url, &second.token, WORKER_TOKEN, good.clone()).await;
    assert_eq!(r.status(), 201);
    // The same bytes again: acknowledged once, not stored twice.
    let r = put(&url, &second.token, WORKER_TOKEN, good.clone()).await;
    assert_eq!(r.status(), 200);
    let ack: serde_json::Value = r.json().await.unwrap();
    assert_eq!(ack["duplicate"], true);
    // … and so is its packed form: the same trace.
    let r = put(
        &url,
        &second.token,
        WORKER_TOKEN,
        proto::packed::pack(&good).unwrap(),
    )
    .await;
    assert_eq!(r.status(), 200);
    // The packed download unpacks to the stored bytes.
    let packed = http()
        .get(format!(
            "{url}/v1/cases/{}/trace?format=packed",
            first.case_id
        ))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap()
        .bytes()
        .await
        .unwrap();
    assert_eq!(proto::packed::unpack(&packed, usize::MAX).unwrap(), good);
    // Different bytes under the winning token, and the late upload of the expired
    // lease: 409, the stored trace unchanged.
    let r = put(
        &url,
        &second.token,
        WORKER_TOKEN,
        trace_of(samples, 3.0).to_bytes(),
    )
    .await;
    assert_eq!(error_of(r, 409).await.error, "trace_conflict");
    let r = put(
        &url,
        &first.token,
        WORKER_TOKEN,
        trace_of(samples, 4.0).to_bytes(),
    )
    .await;
    assert_eq!(error_of(r, 409).await.error, "stale_lease");
    assert_eq!(trace_bytes(&url, first.case_id).await, good);
    let case = case_info(&url, first.case_id).await;
    assert_eq!((case.status, case.attempts), (CaseStatus::Done, 2));
    assert!(
        case.failures[0].contains("lease expired"),
        "{:?}",
        case.failures
    );

    // A reported failure is recorded; after three attempts the case fails with all
    // its reasons.
    let mut failed_id = None;
    for attempt in 1..=3 {
        let g = lease(&url, &worker).await;
        let target = *failed_id.get_or_insert(g.case_id);
        assert_eq!(g.case_id, target);
        let r = http()
            .post(format!("{url}/v1/leases/{}/failure", g.token))
            .bearer_auth(WORKER_TOKEN)
            .json(&serde_json::json!({"reason": format!("diverged (attempt {attempt})")}))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200);
    }
    let failed = case_info(&url, failed_id.unwrap()).await;
    assert_eq!(failed.status, CaseStatus::Failed);
    assert_eq!(failed.failures.len(), 3);

    // Bad listing queries: 422 / 400 with JSON.
    let r = http()
        .get(format!("{url}/v1/cases?status=bogus"))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap();
    error_of(r, 422).await;
    let r = http()
        .get(format!("{url}/v1/cases?limit=abc"))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap();
    error_of(r, 400).await;

    // Operations endpoints.
    let health = http().get(format!("{url}/healthz")).send().await.unwrap();
    assert_eq!(health.status(), 200);
    let metrics = http()
        .get(format!("{url}/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(
        metrics.contains("moorfarm_cases{status=\"done\"} 1"),
        "{metrics}"
    );
    assert!(metrics.contains("moorfarm_uploads_rejected_total"));
    assert!(metrics.contains("moorfarm_http_request_duration_seconds_bucket"));
    let api: serde_json::Value = http()
        .get(format!("{url}/openapi.json"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert!(api["paths"]["/v1/leases/{token}/trace"]["put"].is_object());
    assert!(api["components"]["schemas"]["CampaignSpec"].is_object());
    // Every endpoint of the router is described.
    for (path, method) in [
        ("/v1/campaigns", "post"),
        ("/v1/campaigns", "get"),
        ("/v1/campaigns/{id}", "get"),
        ("/v1/campaigns/{id}/hydro", "get"),
        ("/v1/cases", "get"),
        ("/v1/cases/{id}", "get"),
        ("/v1/cases/{id}/trace", "get"),
        ("/v1/workers", "post"),
        ("/v1/leases", "post"),
        ("/v1/leases/{token}/heartbeat", "post"),
        ("/v1/leases/{token}/trace", "put"),
        ("/v1/leases/{token}/failure", "post"),
        ("/v1/leases/{token}/release", "post"),
        ("/v1/campaigns/{id}/training-runs", "post"),
        ("/v1/campaigns/{id}/training-runs", "get"),
        ("/v1/training-runs/{id}", "get"),
        ("/v1/training-runs/{id}/history", "get"),
        ("/v1/training-runs/{id}/predictions", "get"),
        ("/v1/training-runs/{id}/cancel", "post"),
        ("/v1/models/{id}/predict", "post"),
        ("/healthz", "get"),
        ("/metrics", "get"),
        ("/openapi.json", "get"),
    ] {
        assert!(
            api["paths"][path][method].is_object(),
            "{method} {path} undocumented"
        );
    }
    let _ = id;
    c.stop();
}
