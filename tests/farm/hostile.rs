//! The coordinator under hostile or careless clients: racing uploads on one lease,
//! oversized and stalled bodies, half-sent headers, idle connections past the
//! descriptor limit, made-up methods, unbounded settings, specs naming server files,
//! and the dashboard cookie used for what it must not open. Raw TCP where a client
//! library would be too polite.

use std::io::{Read as _, Write as _};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use proto::Trace;

use super::*;

/// A raw connection to `url`'s host and port.
fn connect(url: &str) -> TcpStream {
    let addr = url.trim_start_matches("http://");
    let s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    s
}

/// What the server sends on `s` before it closes it or `within` passes; the elapsed
/// time until the close (`None`: still open).
fn read_until_close(s: &mut TcpStream, within: Duration) -> (String, Option<Duration>) {
    let start = Instant::now();
    s.set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    let mut got = Vec::new();
    let mut buf = [0u8; 4096];
    while start.elapsed() < within {
        match s.read(&mut buf) {
            Ok(0) => return (String::from_utf8_lossy(&got).into(), Some(start.elapsed())),
            Ok(n) => got.extend_from_slice(&buf[..n]),
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => return (String::from_utf8_lossy(&got).into(), Some(start.elapsed())),
        }
    }
    (String::from_utf8_lossy(&got).into(), None)
}

/// The coordinator's peak resident memory [kB].
fn peak_rss_kb(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn racing_uploads_on_one_lease_never_delete_the_accepted_trace() {
    let scratch = Scratch::new("race");
    let c = Coordinator::start(&scratch.0, 0, 30);
    let url = c.url.clone();
    // 2³ = 8 cases of 20 s: each lease gets four identical uploads at once, and a
    // trace big enough (401 samples) that their writes overlap.
    let id = create_campaign(&url, &small_spec(2, 0, 20.0)).await;
    let worker = register(&url).await;
    for round in 0..8 {
        let grant = lease(&url, &worker).await;
        let body = proto::packed::pack(&trace_of(401, f64::from(round)).to_bytes()).unwrap();
        // Raw connections, each sent all but the last byte, then the last bytes
        // together: the four arrive at the same instant (client set-up staggers
        // requests sent from a library).
        let mut conns: Vec<TcpStream> = (0..4)
            .map(|_| {
                let mut s = connect(&url);
                write!(
                    s,
                    "PUT /v1/leases/{}/trace HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {WORKER_TOKEN}\r\n\
                     Content-Type: {}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                    grant.token,
                    proto::trace::BINARY_MIME,
                    body.len()
                )
                .unwrap();
                s.write_all(&body[..body.len() - 1]).unwrap();
                s
            })
            .collect();
        tokio::time::sleep(Duration::from_millis(100)).await;
        for s in &mut conns {
            s.write_all(&body[body.len() - 1..]).unwrap();
        }
        let mut statuses: Vec<u16> = conns
            .iter_mut()
            .map(|s| {
                let (answer, _) = read_until_close(s, Duration::from_secs(20));
                answer
                    .split(' ')
                    .nth(1)
                    .and_then(|c| c.parse().ok())
                    .unwrap_or_else(|| panic!("no status in {answer:?}"))
            })
            .collect();
        statuses.sort_unstable();
        assert_eq!(statuses, [200, 200, 200, 201], "round {round}");
        // The accepted trace is there and is the uploaded one.
        let stored = trace_bytes(&url, grant.case_id).await;
        assert_eq!(
            Trace::from_bytes(&stored).unwrap(),
            trace_of(401, f64::from(round))
        );
    }
    // One file per case: the losing attempts left none behind.
    let files = std::fs::read_dir(scratch.0.join("moorfarm-data/traces").join(id.to_string()))
        .unwrap()
        .count();
    assert_eq!(files, 8);
    c.stop();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bodies_headers_and_connections_are_bounded() {
    let scratch = Scratch::new("bounded");
    let how = Launch {
        args: vec![
            "--header-timeout-s".into(),
            "2".into(),
            "--body-timeout-s".into(),
            "6".into(),
        ],
        open_files: Some(128),
        ..Launch::default()
    };
    let c = Coordinator::launch(&scratch.0.join("farm.db"), 0, 30, &how).unwrap();
    let url = c.url.clone();
    let pid = c.child.id();
    create_campaign(&url, &small_spec(2, 0, 1.0)).await;
    let worker = register(&url).await;

    // A predict body announced at 400 MiB for a model that does not exist: the 404
    // comes before a byte of the body is sent, and nothing is buffered.
    let before = peak_rss_kb(pid);
    let mut s = connect(&url);
    write!(
        s,
        "POST /v1/models/999/predict HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {WORKER_TOKEN}\r\n\
         Content-Type: application/octet-stream\r\nContent-Length: {}\r\n\r\n",
        400u64 << 20
    )
    .unwrap();
    let (answer, _) = read_until_close(&mut s, Duration::from_secs(3));
    assert!(answer.starts_with("HTTP/1.1 404"), "{answer:?}");
    // … nor one streamed in full.
    let mut s = connect(&url);
    write!(
        s,
        "POST /v1/models/999/predict HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {WORKER_TOKEN}\r\n\
         Content-Length: {}\r\n\r\n",
        64u64 << 20
    )
    .unwrap();
    let chunk = vec![0u8; 1 << 20];
    for _ in 0..64 {
        if s.write_all(&chunk).is_err() {
            break;
        }
    }
    drop(s);
    let grown_mb = (peak_rss_kb(pid) - before) / 1024;
    assert!(grown_mb < 32, "peak memory grew by {grown_mb} MB");

    // Stalled uploads (1,000 bytes announced, 4 sent), one per core and more, do not
    // hold up a real upload…
    let stalls: Vec<TcpStream> = (0..std::thread::available_parallelism().map_or(2, usize::from) + 2)
        .map(|_| {
            let mut s = connect(&url);
            write!(
                s,
                "PUT /v1/leases/x/trace HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {WORKER_TOKEN}\r\n\
                 Content-Length: 1000\r\n\r\nMFTR"
            )
            .unwrap();
            s
        })
        .collect();
    tokio::time::sleep(Duration::from_millis(300)).await;
    let grant = lease(&url, &worker).await;
    let started = Instant::now();
    let r = http()
        .put(format!("{url}/v1/leases/{}/trace", grant.token))
        .bearer_auth(WORKER_TOKEN)
        .body(trace_of(21, 1.0).to_bytes())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201);
    // Queued behind the stalls, it would wait for their 6 s body deadline.
    assert!(
        started.elapsed() < Duration::from_secs(3),
        "{:?}",
        started.elapsed()
    );
    // … and are answered 408 at the body deadline.
    for mut s in stalls {
        let (answer, closed) = read_until_close(&mut s, Duration::from_secs(15));
        assert!(answer.starts_with("HTTP/1.1 408"), "{answer:?}");
        assert!(closed.is_some());
    }

    // Half a request header: closed at the header timeout.
    let mut s = connect(&url);
    s.write_all(b"GET /healthz HTTP/1.1\r\nHo").unwrap();
    let (_, closed) = read_until_close(&mut s, Duration::from_secs(10));
    let closed = closed.expect("a half-sent header holds its connection");
    assert!(closed < Duration::from_secs(8), "{closed:?}");

    // 140 idle connections against 128 descriptors: /healthz still answers once the
    // header timeout has closed the idle ones ahead of it.
    let idle: Vec<TcpStream> = (0..140).map(|_| connect(&url)).collect();
    let started = Instant::now();
    let health = reqwest::Client::builder()
        .timeout(Duration::from_secs(30))
        .build()
        .unwrap()
        .get(format!("{url}/healthz"))
        .send()
        .await
        .unwrap();
    assert_eq!(health.status(), 200);
    assert!(
        started.elapsed() < Duration::from_secs(25),
        "{:?}",
        started.elapsed()
    );
    drop(idle);

    // Made-up methods share one metrics label set: /metrics does not grow with them.
    let size = |text: &str| text.len();
    let metrics = || async {
        http()
            .get(format!("{url}/metrics"))
            .send()
            .await
            .unwrap()
            .text()
            .await
            .unwrap()
    };
    let send_made_up = |n: usize| {
        for k in 0..n {
            let mut s = connect(&url);
            write!(
                s,
                "M{k:05} /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"
            )
            .unwrap();
            let _ = read_until_close(&mut s, Duration::from_secs(5));
        }
    };
    metrics().await;
    send_made_up(5);
    let first = metrics().await;
    send_made_up(50);
    let second = metrics().await;
    assert!(
        !second.contains("method=\"M000"),
        "made-up methods are labels"
    );
    // Only counts change (a few digits each), no new label set.
    assert!(
        size(&second) < size(&first) + 200,
        "{} → {}",
        size(&first),
        size(&second)
    );

    c.stop();

    // SIGTERM while a client stalls mid-body, with timeouts longer than the shutdown
    // deadline: the server still exits within that deadline (10 s).
    let how = Launch {
        args: vec![
            "--header-timeout-s".into(),
            "120".into(),
            "--body-timeout-s".into(),
            "120".into(),
        ],
        ..Launch::default()
    };
    let mut c = Coordinator::launch(&scratch.0.join("farm.db"), 0, 30, &how).unwrap();
    let mut stalled = connect(&c.url);
    write!(
        stalled,
        "PUT /v1/leases/x/trace HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {WORKER_TOKEN}\r\n\
         Content-Length: 10\r\n\r\nMF"
    )
    .unwrap();
    let mut half = connect(&c.url);
    half.write_all(b"GET /healthz HTTP/1.1\r\nHo").unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    signal(&c.child, "TERM");
    let started = Instant::now();
    let status = wait_exit(&mut c.child, Duration::from_secs(20));
    assert!(status.success(), "{status:?}");
    assert!(
        started.elapsed() < Duration::from_secs(16),
        "{:?}",
        started.elapsed()
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn settings_and_models_that_could_harm_the_server_are_refused() {
    let scratch = Scratch::new("specs");
    let models = scratch.0.join("models");
    std::fs::create_dir_all(&models).unwrap();
    let c = Coordinator::start(&scratch.0, 0, 30);
    let url = c.url.clone();
    let post = |spec: serde_json::Value, url: String| async move {
        http()
            .post(format!("{url}/v1/campaigns"))
            .bearer_auth(ADMIN_TOKEN)
            .json(&spec)
            .send()
            .await
            .unwrap()
    };
    let base = serde_json::to_value(small_spec(2, 0, 1.0)).unwrap();
    let with = |path: &str, value: serde_json::Value| {
        let mut v = base.clone();
        let mut at = &mut v;
        let keys: Vec<&str> = path.split('.').collect();
        for k in &keys[..keys.len() - 1] {
            at = &mut at[*k];
        }
        at[keys[keys.len() - 1]] = value;
        v
    };
    // A subnormal step, a microsecond step over 3 h, a trace over the upload limit.
    for (spec, field) in [
        (
            with("settings.dt_s", serde_json::json!(5e-324)),
            "settings.dt_s",
        ),
        (
            with("settings.dt_s", serde_json::json!(1e-6)),
            "settings.dt_s",
        ),
        (
            {
                let mut v = with("settings.dt_s", serde_json::json!(0.02));
                v["settings"]["duration_s"] = serde_json::json!(10_800.0);
                v
            },
            "settings.duration_s",
        ),
    ] {
        let e = error_of(post(spec, url.clone()).await, 422).await;
        assert_eq!(e.field.as_deref(), Some(field), "{e:?}");
    }
    // A hull mesh naming a server file: refused without the model folder, and
    // nothing of the file is read or shown.
    for hull in [
        serde_json::json!({"source": "gdf", "mesh": "/etc/passwd"}),
        serde_json::json!({"source": "gdf", "mesh": "/dev/zero"}),
        serde_json::json!({"source": "wamit", "dir": "/etc", "stem": "passwd", "displaced_volume_m3": 1.0}),
    ] {
        let e = error_of(post(with("model.hull", hull), url.clone()).await, 422).await;
        assert_eq!(e.field.as_deref(), Some("model.hull"), "{e:?}");
        assert!(!e.reason.contains("root:"), "{e:?}");
    }
    c.stop();

    // With a model folder: paths inside it only, regular files within the limit.
    std::os::unix::fs::symlink("/etc/passwd", models.join("escape.gdf")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", models.join("zero.gdf")).unwrap();
    std::fs::File::create(models.join("huge.gdf"))
        .unwrap()
        .set_len(1 << 30)
        .unwrap();
    std::fs::write(models.join("bad.gdf"), "not\na\nmesh\nat all\n").unwrap();
    let how = Launch {
        args: vec!["--model-dir".into(), models.display().to_string()],
        ..Launch::default()
    };
    let c = Coordinator::launch(&scratch.0.join("farm.db"), 0, 30, &how).unwrap();
    let url = c.url.clone();
    for (hull, field) in [
        (
            serde_json::json!({"source": "gdf", "mesh": "/etc/passwd"}),
            "model.hull.mesh",
        ),
        (
            serde_json::json!({"source": "gdf", "mesh": "../../../../etc/passwd"}),
            "model.hull.mesh",
        ),
        (
            serde_json::json!({"source": "gdf", "mesh": "escape.gdf"}),
            "model.hull.mesh",
        ),
        (
            serde_json::json!({"source": "gdf", "mesh": "zero.gdf"}),
            "model.hull.mesh",
        ),
        (
            serde_json::json!({"source": "gdf", "mesh": "huge.gdf"}),
            "model.hull.mesh",
        ),
        (
            serde_json::json!({"source": "gdf", "mesh": "missing.gdf"}),
            "model.hull.mesh",
        ),
        (
            serde_json::json!({"source": "wamit", "dir": ".", "stem": "../etc/passwd", "displaced_volume_m3": 1.0}),
            "model.hull.stem",
        ),
    ] {
        let e = error_of(
            post(with("model.hull", hull.clone()), url.clone()).await,
            422,
        )
        .await;
        assert_eq!(e.field.as_deref(), Some(field), "{hull}: {e:?}");
        assert!(!e.reason.contains(&*models.to_string_lossy()), "{e:?}");
    }
    // A mesh inside the folder that does not parse: refused at creation (its panels
    // are counted there, against the solver's cap and budget), and the reason names
    // the file as the campaign did, not where the server keeps it.
    let r = post(
        with(
            "model.hull",
            serde_json::json!({"source": "gdf", "mesh": "bad.gdf"}),
        ),
        url.clone(),
    )
    .await;
    let e = error_of(r, 422).await;
    assert_eq!(e.field.as_deref(), Some("model.hull"), "{e:?}");
    assert!(e.reason.contains("bad.gdf"), "{e:?}");
    assert!(!e.reason.contains(&*models.to_string_lossy()), "{e:?}");
    // A mesh inside the folder is solved and served; the same name with other
    // contents is another database, the same contents the same one.
    let write_mesh = |panel_m: f64| {
        let hull = sim::bem::oc4::oc4_hull(panel_m);
        sim::bem::gdf::write_gdf(&hull, &models.join("hull.gdf"), "test hull", 9.80665).unwrap();
    };
    let hydro_hash_of = |url: String| async move {
        let mut spec = with(
            "model.hull",
            serde_json::json!({"source": "gdf", "mesh": "hull.gdf"}),
        );
        spec["name"] = serde_json::json!("mesh from the model folder");
        let r = post(spec, url.clone()).await;
        assert_eq!(r.status(), 201);
        let id = r.json::<serde_json::Value>().await.unwrap()["id"]
            .as_i64()
            .unwrap();
        let info = wait_for(&url, id, Duration::from_secs(120), |i| {
            i.hydro != proto::api::HydroStatus::Pending
        })
        .await;
        assert_eq!(info.hydro, proto::api::HydroStatus::Ready);
        assert_eq!(
            info.spec.model.unwrap().hull,
            sim::model::HullSpec::Gdf {
                mesh: "hull.gdf".into(),
                lid: None
            },
            "the stored spec names the file as the campaign did"
        );
        let payload: proto::api::HydroPayload =
            get_json(&url, &format!("/v1/campaigns/{id}/hydro")).await;
        payload.hash
    };
    write_mesh(8.0);
    let first = hydro_hash_of(url.clone()).await;
    assert_eq!(hydro_hash_of(url.clone()).await, first);
    write_mesh(10.0);
    assert_ne!(hydro_hash_of(url.clone()).await, first);
    c.stop();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_dashboard_cookie_opens_only_what_the_dashboard_needs() {
    let scratch = Scratch::new("cookie");
    let c = Coordinator::start(&scratch.0, 0, 30);
    let url = c.url.clone();
    let id = create_campaign(&url, &small_spec(2, 0, 1.0)).await;
    let cookie = format!("moorfarm_token={WORKER_TOKEN}");
    let host = url.trim_start_matches("http://").to_owned();
    // Reads: yes.
    let r = http()
        .get(format!("{url}/v1/campaigns/{id}"))
        .header("cookie", &cookie)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    // The worker protocol: no.
    for path in [
        "/v1/workers",
        "/v1/leases",
        "/v1/leases/x/heartbeat",
        "/v1/leases/x/release",
    ] {
        let r = http()
            .post(format!("{url}{path}"))
            .header("cookie", &cookie)
            .header("origin", format!("http://{host}"))
            .json(&serde_json::json!({"name": "w", "jobs": 1, "worker_id": "x"}))
            .send()
            .await
            .unwrap();
        assert_eq!(error_of(r, 403).await.error, "forbidden", "{path}");
    }
    // A cross-site form POST to predict (another port of this host, text/plain): 403
    // before the model is even looked up; without an Origin, likewise.
    for origin in [Some("http://127.0.0.1:1".to_owned()), None] {
        let mut req = http()
            .post(format!("{url}/v1/models/1/predict"))
            .header("cookie", &cookie)
            .header("content-type", "text/plain")
            .body("x");
        if let Some(o) = &origin {
            req = req.header("origin", o);
        }
        let e = error_of(req.send().await.unwrap(), 403).await;
        assert_eq!(e.error, "cross_origin", "{origin:?}");
    }
    // From the dashboard's own origin it passes authentication (no such model: 404).
    let r = http()
        .post(format!("{url}/v1/models/1/predict"))
        .header("cookie", &cookie)
        .header("origin", format!("http://{host}"))
        .body("x")
        .send()
        .await
        .unwrap();
    assert_eq!(error_of(r, 404).await.error, "not_found");
    // The Bearer scheme in any case (RFC 7235).
    for scheme in ["bearer", "BEARER", "Bearer"] {
        let r = http()
            .get(format!("{url}/v1/campaigns"))
            .header("authorization", format!("{scheme} {WORKER_TOKEN}"))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200, "{scheme}");
    }
    let r = http()
        .get(format!("{url}/v1/campaigns"))
        .header("authorization", format!("Basic {WORKER_TOKEN}"))
        .send()
        .await
        .unwrap();
    error_of(r, 401).await;
    c.stop();
}
