//! Every request bounded, every job cancellable, no input that panics: the fields
//! that took absurd magnitudes, bodies of the wrong JSON shape, `train_when_complete`
//! held to the training endpoint's checks, solves refused where their size is known,
//! and campaigns cancelled and deleted with their leases, traces and solve.

use super::*;

/// `POST {path}` with the admin token and a JSON body.
async fn post(url: &str, path: &str, body: &serde_json::Value) -> reqwest::Response {
    http()
        .post(format!("{url}{path}"))
        .bearer_auth(ADMIN_TOKEN)
        .json(body)
        .send()
        .await
        .unwrap()
}

/// The small spec as JSON, with `edit` applied.
fn spec_json(edit: impl FnOnce(&mut serde_json::Value)) -> serde_json::Value {
    let mut v = serde_json::to_value(small_spec(2, 0, 20.0)).unwrap();
    edit(&mut v);
    v
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn absurd_magnitudes_wrong_shapes_and_unchecked_references_are_refused_by_field() {
    let scratch = Scratch::new("bounded");
    let c = Coordinator::start(&scratch.0, 0, 30);
    let url = c.url.clone();
    let id = create_campaign(&url, &small_spec(2, 0, 20.0)).await;
    let damaged = create_campaign(&url, &small_spec(2, 0, 20.0)).await;

    // A body that is a JSON array is no request: before, `[]` read as every default
    // (a 600-epoch run, here 409 for the unfinished dataset).
    for body in ["[]", "[1]", "null", "3"] {
        let r = http()
            .post(format!("{url}/v1/campaigns/{id}/training-runs"))
            .bearer_auth(ADMIN_TOKEN)
            .header("content-type", "application/json")
            .body(body)
            .send()
            .await
            .unwrap();
        assert_eq!(
            error_of(r, 422).await.field.as_deref(),
            Some("body"),
            "{body}"
        );
    }
    let r = http()
        .post(format!("{url}/v1/campaigns"))
        .bearer_auth(ADMIN_TOKEN)
        .header("content-type", "application/json")
        .body("[]")
        .send()
        .await
        .unwrap();
    assert_eq!(error_of(r, 422).await.field.as_deref(), Some("body"));

    // Seas: every magnitude bounded by what the physics can mean (before, Hs 1e6 m at
    // Tp 1e6 s was simulated and marked done).
    for (edit, field) in [
        (
            serde_json::json!({"sea_state": {"hs_m": 1e6, "tp_s": 1e6}}),
            "sea_state.hs_m",
        ),
        (
            serde_json::json!({"sea_state": {"tp_s": 0.5}}),
            "sea_state.tp_s",
        ),
        (
            serde_json::json!({"sea_state": {"current_m_s": 1e300}}),
            "sea_state.current_m_s",
        ),
        (
            serde_json::json!({"sea_envelope": {"hs_tp": {"from": "ranges",
                "hs_m": {"dist": "uniform", "min": 1.0, "max": 1e308},
                "tp_s": {"dist": "fixed", "value": 10.0}}}}),
            "sea_envelope.hs_tp.hs_m",
        ),
        (
            serde_json::json!({"sea_envelope": {"hs_tp": {"from": "scatter", "diagram": {
                "hs_edges_m": [0.0, 1e308], "tp_edges_s": [5.0, 10.0],
                "probabilities": [[1.0]]}}}}),
            "sea_envelope.hs_tp.diagram.hs_edges_m",
        ),
    ] {
        let body = spec_json(|v| {
            for (k, x) in edit.as_object().unwrap() {
                if k == "sea_state" {
                    for (kk, xx) in x.as_object().unwrap() {
                        v["sea_state"][kk] = xx.clone();
                    }
                } else {
                    v[k] = x.clone();
                }
            }
        });
        let e = error_of(post(&url, "/v1/campaigns", &body).await, 422).await;
        assert!(
            e.field.as_deref().is_some_and(|f| f.starts_with(field)),
            "{edit}: {e:?}"
        );
    }

    // Instruments and schedules: absurd figures are refused, not run (before, a
    // dropout rate of 1e300 per hour hung the training for ever).
    for (body, field) in [
        (
            serde_json::json!({"sensor": {"dropouts_per_h": 1e300, "dropout_mean_s": 1e-300}}),
            "sensor.dropouts_per_h",
        ),
        (
            serde_json::json!({"sensor": {"tension_step_n": 1e300}}),
            "sensor.tension_step_n",
        ),
        (
            serde_json::json!({"config": {"learning_rate": 1e300}}),
            "config.learning_rate",
        ),
        (
            serde_json::json!({"physics": {"features": {"bands_hz": [[0.1, 1e300]]}}}),
            "physics.features.bands_hz[0]",
        ),
        (
            serde_json::json!({"concurrent_folds": 1_000_000}),
            "concurrent_folds",
        ),
    ] {
        let r = post(&url, &format!("/v1/campaigns/{id}/training-runs"), &body).await;
        assert_eq!(
            error_of(r, 422).await.field.as_deref(),
            Some(field),
            "{body}"
        );
    }

    // train_when_complete is held to the training endpoint's checks (before, each of
    // these was stored and the run failed late, scored on its own data, or was
    // commissioned from damaged records).
    for (wanted, field) in [
        (
            serde_json::json!({"test_campaigns": [{"name": "t", "campaign_id": 999}]}),
            "train_when_complete.test_campaigns[0].campaign_id",
        ),
        (
            serde_json::json!({"physics": {}, "monitoring": [{"name": "m", "campaign_id": 999}]}),
            "train_when_complete.monitoring[0].campaign_id",
        ),
        (
            serde_json::json!({"physics": {"features": {"commissioning": true}},
                "commissioning": {"campaign_id": damaged}}),
            "train_when_complete.commissioning.campaign_id",
        ),
        (
            serde_json::json!({"test_campaigns": [{"name": "t", "campaign_id": id}]}),
            "train_when_complete.test_campaigns[0].campaign_id",
        ),
    ] {
        let mut body = spec_json(|_| {});
        if wanted["test_campaigns"][0]["campaign_id"] == id {
            // Another record length than the test set's: a CNN reads a fixed one.
            body["settings"]["duration_s"] = serde_json::json!(30.0);
        }
        body["train_when_complete"] = wanted.clone();
        let e = error_of(post(&url, "/v1/campaigns", &body).await, 422).await;
        assert_eq!(e.field.as_deref(), Some(field), "{wanted}: {e:?}");
    }
    // A physics identifier on records too coarse for its bands: refused at the start.
    let mut coarse = small_spec(2, 0, 200.0);
    coarse.settings.dt_s = 4.0;
    let coarse = create_campaign(&url, &coarse).await;
    let r = post(
        &url,
        &format!("/v1/campaigns/{coarse}/training-runs"),
        &serde_json::json!({"physics": {}}),
    )
    .await;
    assert_eq!(
        error_of(r, 422).await.field.as_deref(),
        Some("physics.features.bands_hz")
    );

    // Solves past the panel cap or the budget are refused at creation, where the
    // panel count is known (before, at the solve).
    for (panel, omegas, field) in [(0.5, 40, "model.hull"), (1.0, 400, "model.omega_count")] {
        let body = spec_json(|v| {
            v["model"]["hull"]["panel_size_m"] = serde_json::json!(panel);
            v["model"]["omega_count"] = serde_json::json!(omegas);
        });
        let e = error_of(post(&url, "/v1/campaigns", &body).await, 422).await;
        assert_eq!(
            e.field.as_deref(),
            Some(field),
            "{panel} m, {omegas}: {e:?}"
        );
    }
    // The history's page bounds.
    for query in ["?limit=0", "?limit=10001", "?after_epoch=-1"] {
        let r = http()
            .get(format!("{url}/v1/training-runs/1/history{query}"))
            .bearer_auth(WORKER_TOKEN)
            .send()
            .await
            .unwrap();
        assert!(
            matches!(r.status().as_u16(), 404 | 422),
            "{query}: {}",
            r.status()
        );
    }
    c.stop();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_campaign_is_cancelled_with_its_leases_and_deleted_with_its_traces() {
    let scratch = Scratch::new("cancel");
    let c = Coordinator::start(&scratch.0, 0, 30);
    let url = c.url.clone();
    let id = create_campaign(&url, &small_spec(2, 0, 20.0)).await;
    let other = create_campaign(&url, &small_spec(2, 0, 20.0)).await;
    let worker = register(&url).await;
    // One case done by hand, one leased, six queued.
    let done = lease(&url, &worker).await;
    let api = client(&url, WORKER_TOKEN);
    let bytes = proto::packed::pack(&trace_of(401, 1.0).to_bytes()).unwrap();
    api.upload(&done.token, bytes.clone(), 1.0).await.unwrap();
    let held = lease(&url, &worker).await;
    assert_eq!(campaign(&url, id).await.counts.done, 1);
    let files = |campaign: i64| {
        std::fs::read_dir(scratch.0.join(format!("moorfarm-data/traces/{campaign}")))
            .map(|d| d.count())
            .unwrap_or(0)
    };
    assert_eq!(files(id), 1);

    // Only the admin token cancels.
    let r = http()
        .post(format!("{url}/v1/campaigns/{id}/cancel"))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 403);
    let r = post(
        &url,
        &format!("/v1/campaigns/{id}/cancel"),
        &serde_json::json!({}),
    )
    .await;
    assert_eq!(r.status(), 200);
    let cancelled: proto::api::CampaignCancelled = r.json().await.unwrap();
    assert_eq!(cancelled.cases_ended, 7);
    let info = campaign(&url, id).await;
    assert!(info.cancelled_ms.is_some());
    assert_eq!(
        (
            info.counts.done,
            info.counts.failed,
            info.counts.queued,
            info.counts.leased
        ),
        (1, 7, 0, 0)
    );
    // The lease that was out is stale: its upload is refused and nothing changes.
    let e = api
        .upload(&held.token, bytes.clone(), 1.0)
        .await
        .unwrap_err();
    assert!(
        matches!(
            e,
            worker::client::ClientError::Stale
                | worker::client::ClientError::Refused { status: 409, .. }
        ),
        "{e}"
    );
    assert_eq!(campaign(&url, id).await.counts.done, 1);
    // Cancelling again ends nothing more; the other campaign is untouched.
    let again: proto::api::CampaignCancelled = post(
        &url,
        &format!("/v1/campaigns/{id}/cancel"),
        &serde_json::json!({}),
    )
    .await
    .json()
    .await
    .unwrap();
    assert_eq!(again.cases_ended, 0);
    assert_eq!(campaign(&url, other).await.counts.queued, 8);

    // Deleted: its rows and its trace file go, the other campaign stays.
    let r = http()
        .delete(format!("{url}/v1/campaigns/{id}"))
        .bearer_auth(ADMIN_TOKEN)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    let r = http()
        .get(format!("{url}/v1/campaigns/{id}"))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 404);
    assert_eq!(files(id), 0);
    let r = http()
        .delete(format!("{url}/v1/campaigns/{id}"))
        .bearer_auth(ADMIN_TOKEN)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 404);
    assert_eq!(campaign(&url, other).await.counts.queued, 8);
    c.stop();
    // A restart's audit finds nothing missing or left over.
    let c = Coordinator::start(&scratch.0, 0, 30);
    assert_eq!(campaign(&c.url, other).await.counts.total(), 8);
    c.stop();
}
