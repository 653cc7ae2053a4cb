//! Training through the coordinator: 409 while the dataset is incomplete, a run on a
//! finished campaign with its history, metrics, LHS predictions and a served model,
//! bad prediction inputs refused, a long run resumed after a restart and cancelled, a
//! cross-validation resumed after a restart with its finished folds kept; each run in
//! a training process of its own, whose death fails the run with the reason and which
//! does not outlive a killed coordinator.

use std::time::Duration;

use super::*;

async fn run_status(url: &str, id: i64) -> serde_json::Value {
    get_json(url, &format!("/v1/training-runs/{id}")).await
}

/// The run's status once it is done or failed (at most 120 s).
async fn until_finished(url: &str, id: i64) -> serde_json::Value {
    let start_t = std::time::Instant::now();
    loop {
        let s = run_status(url, id).await;
        if s["status"] == "done" || s["status"] == "failed" {
            return s;
        }
        assert!(start_t.elapsed() < Duration::from_secs(120), "{s}");
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

/// Cancels run `id` (202) and waits until it reads `cancelled`: within the cancel's
/// grace (1 s) and the control poll, whatever the stage (5 s with a debug build's
/// slack; before, a cancel waited for the epoch or stage to end).
async fn cancel(url: &str, id: i64) {
    let r = http()
        .post(format!("{url}/v1/training-runs/{id}/cancel"))
        .bearer_auth(ADMIN_TOKEN)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let start_t = std::time::Instant::now();
    loop {
        let s = run_status(url, id).await;
        if s["status"] == "cancelled" {
            return;
        }
        assert!(start_t.elapsed() < Duration::from_secs(5), "{s}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

async fn start(url: &str, campaign: i64, body: serde_json::Value) -> reqwest::Response {
    http()
        .post(format!("{url}/v1/campaigns/{campaign}/training-runs"))
        .bearer_auth(ADMIN_TOKEN)
        .json(&body)
        .send()
        .await
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_finished_campaign_trains_serves_predictions_and_runs_can_be_cancelled() {
    let scratch = Scratch::new("training");
    let c = Coordinator::start(&scratch.0, 0, 30);
    let url = c.url.clone();
    let id = create_campaign(&url, &small_spec(3, 4, 20.0)).await;
    // Incomplete: 409 with a reason.
    let r = start(&url, id, serde_json::json!({})).await;
    assert_eq!(r.status(), 409);
    // A bad request is refused before that, naming the field.
    let r = start(&url, id, serde_json::json!({"concurrent_folds": 0})).await;
    assert_eq!(r.status(), 422);
    let body: serde_json::Value = r.json().await.unwrap();
    assert_eq!(body["field"], "concurrent_folds", "{body}");
    let r = start(&url, id, serde_json::json!({"cross_validation_epochs": 0})).await;
    assert_eq!(r.status(), 422);
    let body: serde_json::Value = r.json().await.unwrap();
    assert_eq!(body["field"], "cross_validation_epochs", "{body}");
    // Named test sets must be other campaigns that exist, with records of this length;
    // the sensor model's figures are checked by name.
    for (test, field) in [
        (
            serde_json::json!({"name": "self", "campaign_id": id}),
            "test_campaigns[0].campaign_id",
        ),
        (
            serde_json::json!({"name": "none", "campaign_id": 999}),
            "test_campaigns[0].campaign_id",
        ),
        (
            serde_json::json!({"name": " ", "campaign_id": 999}),
            "test_campaigns[0].name",
        ),
    ] {
        let r = start(&url, id, serde_json::json!({"test_campaigns": [test]})).await;
        assert_eq!(r.status(), 422);
        let body: serde_json::Value = r.json().await.unwrap();
        assert_eq!(body["field"], field, "{body}");
    }
    let r = start(
        &url,
        id,
        serde_json::json!({"sensor": {"noise_fraction": -1}}),
    )
    .await;
    assert_eq!(r.status(), 422);
    let body: serde_json::Value = r.json().await.unwrap();
    assert_eq!(body["field"], "sensor.noise_fraction", "{body}");
    let mut w = start_worker(&url, &scratch.0.join("w"), 2, true);
    wait_for(&url, id, Duration::from_secs(240), |i| i.counts.done == 31).await;
    assert!(wait_exit(&mut w, Duration::from_secs(60)).success());
    let quick =
        serde_json::json!({"config": {"epochs": 3, "batch_size": 8, "learning_rate": 0.001}});
    let r = start(&url, id, quick.clone()).await;
    assert_eq!(r.status(), 201);
    let run: serde_json::Value = r.json().await.unwrap();
    let run_id = run["id"].as_i64().unwrap();
    // One run per campaign at a time.
    let again = start(&url, id, quick).await;
    assert_eq!(again.status(), 409);
    let status = until_finished(&url, run_id).await;
    assert_eq!(status["status"], "done", "{status}");
    assert_eq!(status["epoch"], 3);
    // The run's document carries the last epoch; the history is its own resource, in
    // pages.
    assert!(status.get("history").is_none(), "{status}");
    assert_eq!(status["last_epoch"]["epoch"], 3);
    let history: Vec<proto::training::EpochRecord> =
        get_json(&url, &format!("/v1/training-runs/{run_id}/history")).await;
    assert_eq!(
        history.iter().map(|r| r.epoch).collect::<Vec<_>>(),
        [1, 2, 3]
    );
    let page: Vec<proto::training::EpochRecord> = get_json(
        &url,
        &format!("/v1/training-runs/{run_id}/history?after_epoch=1&limit=1"),
    )
    .await;
    assert_eq!(page.iter().map(|r| r.epoch).collect::<Vec<_>>(), [2]);
    assert!(
        status["metrics"]["test_lhs"]["overall"]["mse"]
            .as_f64()
            .unwrap()
            .is_finite()
    );
    let predictions: Vec<serde_json::Value> = http()
        .get(format!("{url}/v1/training-runs/{run_id}/predictions"))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(predictions.len(), 4);
    // The served model: a stored trace in, three reductions out.
    let bytes = trace_bytes(&url, 1).await;
    let r = http()
        .post(format!("{url}/v1/models/{run_id}/predict"))
        .bearer_auth(WORKER_TOKEN)
        .header("content-type", proto::trace::BINARY_MIME)
        .body(bytes.clone())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let p: serde_json::Value = r.json().await.unwrap();
    assert_eq!(p["reductions"].as_array().unwrap().len(), 3);
    // The same as JSON.
    let trace = proto::Trace::from_bytes(&bytes).unwrap();
    let r = http()
        .post(format!("{url}/v1/models/{run_id}/predict"))
        .bearer_auth(WORKER_TOKEN)
        .json(&trace)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(r.json::<serde_json::Value>().await.unwrap(), p);
    // Wrong shape and non-finite input: 422.
    let mut short = trace.clone();
    for ch in &mut short.channels {
        ch.truncate(100);
    }
    let r = http()
        .post(format!("{url}/v1/models/{run_id}/predict"))
        .bearer_auth(WORKER_TOKEN)
        .header("content-type", proto::trace::BINARY_MIME)
        .body(short.to_bytes())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 422);
    let mut nan = trace.clone();
    nan.channels[3][5] = f32::NAN;
    let r = http()
        .post(format!("{url}/v1/models/{run_id}/predict"))
        .bearer_auth(WORKER_TOKEN)
        .header("content-type", proto::trace::BINARY_MIME)
        .body(nan.to_bytes())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 422);
    // A long run, cancelled.
    let r = start(
        &url,
        id,
        serde_json::json!({"config": {"epochs": 10000, "batch_size": 8}}),
    )
    .await;
    let long_id = r.json::<serde_json::Value>().await.unwrap()["id"]
        .as_i64()
        .unwrap();
    loop {
        if run_status(&url, long_id).await["epoch"]
            .as_i64()
            .unwrap_or(0)
            >= 2
        {
            break;
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    // The coordinator stops mid-run; restarted, the run resumes from its checkpoint.
    let port = c.port;
    c.stop();
    let c = Coordinator::start(&scratch.0, port, 30);
    let after_restart = run_status(&url, long_id).await;
    let e0 = after_restart["epoch"].as_i64().unwrap();
    assert!(e0 >= 2, "{after_restart}");
    assert_eq!(after_restart["restarts"], 1);
    assert!(
        after_restart["error"].as_str().unwrap().contains("resumed"),
        "{after_restart}"
    );
    let start_t = std::time::Instant::now();
    let resumed = loop {
        let s = run_status(&url, long_id).await;
        if s["epoch"].as_i64().unwrap() != e0 {
            break s;
        }
        assert!(start_t.elapsed() < Duration::from_secs(60), "{s}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    let e1 = resumed["epoch"].as_i64().unwrap();
    assert!(e1 > e0, "continued from epoch {e0}, not from 0: now {e1}");
    let history: Vec<proto::training::EpochRecord> =
        get_json(&url, &format!("/v1/training-runs/{long_id}/history")).await;
    let epochs: Vec<i64> = history.iter().map(|r| r.epoch as i64).collect();
    assert!(
        epochs.len() as i64 >= e1 && epochs == (1..=epochs.len() as i64).collect::<Vec<_>>(),
        "history kept across the restart: {epochs:?} at epoch {e1}"
    );
    cancel(&url, long_id).await;

    // A cross-validation interrupted by a restart keeps its finished folds: the first
    // fold to finish is visible while the other trains, and is not trained again
    // afterwards. One fold at a time: two side by side (the default on 2 cores) finish
    // within milliseconds of each other, too close to stop the coordinator between.
    // The folds train on their own epoch budget (`cross_validation_epochs`).
    let r = start(
        &url,
        id,
        serde_json::json!({"config": {"epochs": 40, "batch_size": 8, "learning_rate": 0.001},
            "cross_validation_folds": 2, "concurrent_folds": 1,
            "cross_validation_epochs": 30}),
    )
    .await;
    let cv_id = r.json::<serde_json::Value>().await.unwrap()["id"]
        .as_i64()
        .unwrap();
    let start_t = std::time::Instant::now();
    let partial = loop {
        let s = run_status(&url, cv_id).await;
        if s["metrics"]["cross_validation"]["folds"]
            .as_array()
            .is_some_and(|f| f.len() == 1)
        {
            break s;
        }
        assert_ne!(
            s["status"], "done",
            "ended before one fold was seen alone: {s}"
        );
        assert!(start_t.elapsed() < Duration::from_secs(120), "{s}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    c.stop();
    assert_eq!(partial["status"], "running", "{partial}");
    assert!(partial["metrics"]["test_lhs"]["overall"]["r2"].is_number());
    assert_eq!(partial["metrics"]["cross_validation"]["folds_planned"], 2);
    let kept = &partial["metrics"]["cross_validation"]["folds"][0];
    let fold = kept["fold"].as_u64().unwrap();
    let result = scratch.0.join(format!(
        "moorfarm-data/runs/{cv_id}/cv/fold-{fold}/result.json"
    ));
    let written = std::fs::metadata(&result).unwrap().modified().unwrap();
    let fold_config: serde_json::Value =
        serde_json::from_slice(&std::fs::read(result.with_file_name("config.json")).unwrap())
            .unwrap();
    assert_eq!(
        fold_config["train"]["epochs"], 30,
        "the folds' budget: {fold_config}"
    );
    assert_eq!(
        fold_config["train"]["learning_rate"], 0.001,
        "{fold_config}"
    );
    let c = Coordinator::start(&scratch.0, port, 30);
    let done = until_finished(&url, cv_id).await;
    assert_eq!(done["status"], "done", "{done}");
    let cv = &done["metrics"]["cross_validation"];
    assert_eq!(cv["folds"].as_array().unwrap().len(), 2);
    assert_eq!(
        &cv["folds"][usize::try_from(fold - 1).unwrap()],
        kept,
        "fold {fold} kept"
    );
    assert!(cv["mean"]["overall"]["mse"].is_number());
    assert_eq!(
        std::fs::metadata(&result).unwrap().modified().unwrap(),
        written,
        "fold {fold} not trained again"
    );
    c.stop();
}

/// A physics identifier's configuration for the 20 s records of `small_spec`: two
/// wave bands on 6.4 s segments, a short likelihood climb.
fn short_record_physics() -> serde_json::Value {
    serde_json::json!({
        "features": {"skip_s": 2.0, "segment": 128, "bands_hz": [[0.1, 0.3], [0.3, 0.6]]},
        "gp": {"iterations": 30}
    })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_physics_identifier_trains_serves_intervals_and_follows_a_damage_event() {
    let scratch = Scratch::new("physics");
    let c = Coordinator::start(&scratch.0, 0, 30);
    let url = c.url.clone();
    let id = create_campaign(&url, &small_spec(3, 4, 20.0)).await;
    // One 40 s record whose line 1 loses 60 % of its stiffness at 20 s.
    let mut long = small_spec(0, 1, 40.0);
    long.settings.damage_step = Some(proto::settings::DamageStep {
        at_s: 20.0,
        reductions: proto::Reductions::from_fractions([0.6, 0.0, 0.0]).unwrap(),
    });
    let monitoring = create_campaign(&url, &long).await;
    // Bad physics requests are refused naming the field.
    for (body, field) in [
        (
            serde_json::json!({"physics": {"features": {"segment": 4}}}),
            "physics.features.segment",
        ),
        (
            serde_json::json!({"physics": {}, "cross_validation_folds": 2}),
            "cross_validation_folds",
        ),
        (
            serde_json::json!({"monitoring": [{"name": "m", "campaign_id": monitoring}]}),
            "monitoring",
        ),
        (
            serde_json::json!({"physics": {}, "monitoring": [{"name": "m", "campaign_id": 999}]}),
            "monitoring[0].campaign_id",
        ),
    ] {
        let r = start(&url, id, body).await;
        assert_eq!(r.status(), 422);
        let body: serde_json::Value = r.json().await.unwrap();
        assert_eq!(body["field"], field, "{body}");
    }
    let mut w = start_worker(&url, &scratch.0.join("w"), 2, true);
    wait_for(&url, id, Duration::from_secs(240), |i| i.counts.done == 31).await;
    wait_for(&url, monitoring, Duration::from_secs(240), |i| {
        i.counts.done == 1
    })
    .await;
    assert!(wait_exit(&mut w, Duration::from_secs(60)).success());
    let r = start(
        &url,
        id,
        serde_json::json!({"physics": short_record_physics(),
            "monitoring": [{"name": "line 1 fails", "campaign_id": monitoring}]}),
    )
    .await;
    assert_eq!(r.status(), 201);
    let run_id = r.json::<serde_json::Value>().await.unwrap()["id"]
        .as_i64()
        .unwrap();
    let status = until_finished(&url, run_id).await;
    assert_eq!(status["status"], "done", "{status}");
    // Half the 4 LHS cases calibrate, half test; the scores carry the intervals.
    let u = &status["metrics"]["test_lhs"]["uncertainty"];
    assert_eq!(u["nominal_coverage"], 0.9, "{status}");
    assert_eq!(u["reliability"].as_array().unwrap().len(), 7, "{u}");
    let predictions: Vec<proto::training::CasePrediction> =
        get_json(&url, &format!("/v1/training-runs/{run_id}/predictions")).await;
    assert_eq!(predictions.len(), 2);
    assert!(predictions.iter().all(|p| p.identification.is_some()));
    // Served: a record in, reductions with intervals, probabilities, verdict, flag out.
    let bytes = trace_bytes(&url, 1).await;
    let r = http()
        .post(format!("{url}/v1/models/{run_id}/predict"))
        .bearer_auth(WORKER_TOKEN)
        .header("content-type", proto::trace::BINARY_MIME)
        .body(bytes.clone())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let p: proto::training::Prediction = r.json().await.unwrap();
    let (lower, upper) = (p.lower.unwrap(), p.upper.unwrap());
    for l in 0..3 {
        assert!(lower[l] <= f64::from(p.percent[l]) && f64::from(p.percent[l]) <= upper[l]);
    }
    assert!(p.verdict.is_some() && p.out_of_distribution.is_some() && p.p_damaged.is_some());
    // Too short for one spectral segment: 422 naming the trace.
    let mut short = proto::Trace::from_bytes(&bytes).unwrap();
    for ch in &mut short.channels {
        ch.truncate(50);
    }
    let r = http()
        .post(format!("{url}/v1/models/{run_id}/predict"))
        .bearer_auth(WORKER_TOKEN)
        .json(&short)
        .send()
        .await
        .unwrap();
    assert_eq!(error_of(r, 422).await.field.as_deref(), Some("trace"));
    // Records sampled too coarsely for the identifier's bands (its upper band reaches
    // 0.6 Hz; a 2 s or 5 s step resolves 0.25 or 0.1 Hz): 422 naming the trace, on
    // predict and monitor alike, with the dashboard's cookie too. Before, the band's
    // first bin lay past the spectrum and slicing it was a 500.
    for dt_s in [2.0, 5.0] {
        let mut coarse = proto::Trace::with_capacity(dt_s, 400);
        for k in 0..400 {
            let s = (k as f64 * 0.7).sin();
            coarse.push([
                s,
                0.1 * s,
                0.2 * s,
                0.1 * s,
                0.5 * s,
                0.1 * s,
                1.1e6 + 4e4 * s,
                1.1e6,
                1.1e6,
            ]);
        }
        for (path, cookie) in [
            ("predict", false),
            ("monitor?window_s=700&step_s=200", false),
            ("predict", true),
        ] {
            let request = http()
                .post(format!("{url}/v1/models/{run_id}/{path}"))
                .json(&coarse);
            let request = if cookie {
                request
                    .header("cookie", format!("moorfarm_token={WORKER_TOKEN}"))
                    .header("origin", &url)
            } else {
                request.bearer_auth(WORKER_TOKEN)
            };
            let e = error_of(request.send().await.unwrap(), 422).await;
            assert_eq!(e.field.as_deref(), Some("trace"), "{dt_s} s, {path}");
            assert!(e.reason.contains("Hz"), "{}", e.reason);
        }
    }
    // The history is served a page at a time (a physics run has none: no epochs).
    let page: Vec<proto::training::EpochRecord> = get_json(
        &url,
        &format!("/v1/training-runs/{run_id}/history?after_epoch=0&limit=5"),
    )
    .await;
    assert!(page.is_empty());
    // Monitoring over the API: the 40 s record in 20 s windows, 10 s apart.
    let long_case = all_cases(&url, monitoring).await[0].id;
    let long_bytes = trace_bytes(&url, long_case).await;
    let monitor = |query: &'static str| {
        http()
            .post(format!("{url}/v1/models/{run_id}/monitor{query}"))
            .bearer_auth(WORKER_TOKEN)
            .header("content-type", proto::trace::BINARY_MIME)
            .body(long_bytes.clone())
            .send()
    };
    let r = monitor("?step_s=10").await.unwrap();
    assert_eq!(r.status(), 200);
    let m: proto::identification::Monitoring = r.json().await.unwrap();
    assert_eq!(m.window_s, 20.0, "the identifier's record length");
    assert_eq!(
        m.windows.iter().map(|w| w.start_s).collect::<Vec<_>>(),
        vec![0.0, 10.0, 20.0]
    );
    for (query, field) in [
        ("?window_s=100", "window_s"),
        ("?step_s=0", "step_s"),
        ("?step_s=0.001", "step_s"),
        ("?window_s=nan", "window_s"),
    ] {
        let r = monitor(query).await.unwrap();
        assert_eq!(
            error_of(r, 422).await.field.as_deref(),
            Some(field),
            "{query}"
        );
    }
    // The run followed the monitoring campaign's record, damage event included.
    let records: Vec<proto::identification::MonitoredRecord> = serde_json::from_slice(
        &std::fs::read(
            scratch
                .0
                .join(format!("moorfarm-data/runs/{run_id}/monitoring.json")),
        )
        .unwrap(),
    )
    .unwrap();
    assert_eq!(records.len(), 1);
    assert_eq!(records[0].damage_step.unwrap().at_s, 20.0);
    assert!(records[0].monitoring.windows.len() >= 2);
    // The dashboard's run page shows the identifier and its intervals.
    let page = http()
        .get(format!("{url}/training-runs/{run_id}"))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(page.contains("run-identifier\">physics") && page.contains("Intervals (90 %)"));
    c.stop();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_campaign_with_train_when_complete_trains_by_itself_when_its_cases_finish() {
    let scratch = Scratch::new("autotrain");
    let c = Coordinator::start(&scratch.0, 0, 30);
    let url = c.url.clone();
    // A bad request is refused at creation, naming the field.
    let mut spec = small_spec(3, 4, 20.0);
    let request = |config: proto::training::TrainConfig| proto::training::TrainingRequest {
        config,
        ..proto::training::TrainingRequest::default()
    };
    spec.train_when_complete = Some(request(proto::training::TrainConfig {
        batch_size: 0,
        ..proto::training::TrainConfig::default()
    }));
    let r = http()
        .post(format!("{url}/v1/campaigns"))
        .bearer_auth(ADMIN_TOKEN)
        .json(&spec)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 422);
    let body: serde_json::Value = r.json().await.unwrap();
    assert_eq!(
        body["field"], "train_when_complete.config.batch_size",
        "{body}"
    );
    spec.train_when_complete = Some(request(proto::training::TrainConfig {
        epochs: 2,
        batch_size: 8,
        learning_rate: 0.001,
        ..proto::training::TrainConfig::default()
    }));
    let id = create_campaign(&url, &spec).await;
    let runs = |url: String| async move {
        http()
            .get(format!("{url}/v1/campaigns/{id}/training-runs"))
            .bearer_auth(WORKER_TOKEN)
            .send()
            .await
            .unwrap()
            .json::<Vec<serde_json::Value>>()
            .await
            .unwrap()
    };
    assert!(
        runs(url.clone()).await.is_empty(),
        "nothing before the cases finish"
    );
    let mut w = start_worker(&url, &scratch.0.join("w"), 2, true);
    wait_for(&url, id, Duration::from_secs(240), |i| i.counts.done == 31).await;
    assert!(wait_exit(&mut w, Duration::from_secs(60)).success());
    let start_t = std::time::Instant::now();
    let run = loop {
        if let Some(r) = runs(url.clone()).await.first() {
            if r["status"] == "done" {
                break r.clone();
            }
        }
        assert!(
            start_t.elapsed() < Duration::from_secs(120),
            "no automatic run"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    assert_eq!(run["epoch"], 2);
    assert_eq!(runs(url.clone()).await.len(), 1, "started once");
    c.stop();
}

/// Live `coordinator train-run` processes whose parent is `parent` (Linux `/proc`).
fn training_processes_of(parent: u32) -> Vec<u32> {
    let Ok(dir) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    dir.flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|&pid| {
            let cmdline = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
            let training = cmdline.split(|&b| b == 0).any(|a| a == b"train-run");
            training
                && process_state(pid).is_some_and(|(state, ppid)| state != 'Z' && ppid == parent)
        })
        .collect()
}

/// State letter and parent of process `pid`; `None` once it is gone.
fn process_state(pid: u32) -> Option<(char, u32)> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // `pid (comm) state ppid …`: comm may hold spaces and parentheses.
    let mut fields = stat.rsplit_once(") ")?.1.split_whitespace();
    let state = fields.next()?.chars().next()?;
    Some((state, fields.next()?.parse().ok()?))
}

/// Waits until process `pid` is gone or a zombie (at most 10 s), failing with `why`.
async fn until_gone(pid: u32, why: &str) {
    let start_t = std::time::Instant::now();
    while process_state(pid).is_some_and(|(state, _)| state != 'Z') {
        assert!(start_t.elapsed() < Duration::from_secs(10), "{why}: {pid}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Waits until run `id` has finished an epoch and returns its training process.
async fn training_process(url: &str, id: i64, coordinator: u32) -> u32 {
    let start_t = std::time::Instant::now();
    loop {
        let s = run_status(url, id).await;
        let pids = training_processes_of(coordinator);
        if s["epoch"].as_u64().is_some_and(|e| e >= 1) && !pids.is_empty() {
            assert_eq!(pids.len(), 1, "one training process per run: {pids:?}");
            return pids[0];
        }
        assert!(s["status"] == "running" || s["status"] == "queued", "{s}");
        assert!(start_t.elapsed() < Duration::from_secs(120), "{s}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

#[cfg(target_os = "linux")]
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn runs_train_in_a_process_whose_death_fails_the_run_and_which_dies_with_the_coordinator() {
    let scratch = Scratch::new("training-process");
    let c = Coordinator::start(&scratch.0, 0, 30);
    let url = c.url.clone();
    let id = create_campaign(&url, &small_spec(3, 4, 20.0)).await;
    let mut w = start_worker(&url, &scratch.0.join("w"), 2, true);
    wait_for(&url, id, Duration::from_secs(240), |i| i.counts.done == 31).await;
    assert!(wait_exit(&mut w, Duration::from_secs(60)).success());
    let long =
        serde_json::json!({"config": {"epochs": 2000, "batch_size": 8, "learning_rate": 0.001}});

    // A training process killed mid-run (as the kernel's out-of-memory killer would):
    // the run fails with the reason, the coordinator goes on serving.
    let r = start(&url, id, long.clone()).await;
    assert_eq!(r.status(), 201);
    let first = r.json::<serde_json::Value>().await.unwrap()["id"]
        .as_i64()
        .unwrap();
    let pid = training_process(&url, first, c.child.id()).await;
    signal_pid(pid, "KILL");
    let failed = until_finished(&url, first).await;
    assert_eq!(failed["status"], "failed", "{failed}");
    let reason = failed["error"].as_str().unwrap_or_default();
    assert!(
        reason.contains("training process ended without a result") && reason.contains('9'),
        "{failed}"
    );

    // The coordinator killed outright: its training process stops too (no orphan
    // keeps writing the run folder), and the restarted coordinator resumes the run.
    let r = start(&url, id, long).await;
    assert_eq!(r.status(), 201, "a failed run does not block the next");
    let second = r.json::<serde_json::Value>().await.unwrap()["id"]
        .as_i64()
        .unwrap();
    let pid = training_process(&url, second, c.child.id()).await;
    let port = c.port;
    drop(c); // SIGKILL
    until_gone(pid, "a training process outlived its coordinator").await;
    let c = Coordinator::start(&scratch.0, port, 30);
    let resumed = training_process(&url, second, c.child.id()).await;
    assert_ne!(resumed, pid);
    let s = run_status(&url, second).await;
    assert_eq!(s["restarts"], 1, "{s}");
    cancel(&url, second).await;
    until_gone(resumed, "a cancelled run's process exits").await;
    c.stop();
}
