//! The dashboard in a real browser (Debian's chromium driven through chromedriver's
//! WebDriver protocol): sign-in, the campaign list and the progress numbers and case
//! table of a campaign equal to the API's, the trace viewer's nine charts, the
//! training page and its predict form answering what the API answers. Screenshots go
//! to `target/tmp/dashboard-*.png`.
//!
//! Without chromedriver the test says so and passes, unless `MOORFARM_REQUIRE_BROWSER`
//! is set (as `.ci/run` does after installing it).

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use base64::Engine as _;
use serde_json::{Value, json};

use super::*;

/// The WebDriver session of one headless chromium.
struct Browser {
    driver: Child,
    base: String,
    session: String,
}

impl Browser {
    async fn start() -> Option<Self> {
        let driver_bin = ["/usr/bin/chromedriver", "/usr/lib/chromium/chromedriver"]
            .into_iter()
            .find(|p| Path::new(p).exists())?;
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let driver = Command::new(driver_bin)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let base = format!("http://127.0.0.1:{port}");
        let start = Instant::now();
        while http().get(format!("{base}/status")).send().await.is_err() {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "chromedriver did not start"
            );
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": "/usr/bin/chromium",
                "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1300,1600"]
            }
        }}});
        let r: Value = http()
            .post(format!("{base}/session"))
            .json(&caps)
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        let session = r["value"]["sessionId"]
            .as_str()
            .unwrap_or_else(|| panic!("no WebDriver session: {r}"))
            .to_owned();
        Some(Self {
            driver,
            base,
            session,
        })
    }

    async fn call(&self, method: reqwest::Method, path: &str, body: Option<Value>) -> Value {
        let url = format!("{}/session/{}{path}", self.base, self.session);
        let mut req = http().request(method, url);
        if let Some(b) = body {
            req = req.json(&b);
        }
        let v: Value = req.send().await.unwrap().json().await.unwrap();
        assert!(v["value"].get("error").is_none(), "WebDriver {path}: {v}");
        v["value"].clone()
    }

    async fn go(&self, url: &str) {
        self.call(reqwest::Method::POST, "/url", Some(json!({ "url": url })))
            .await;
    }

    async fn js(&self, script: &str) -> Value {
        self.call(
            reqwest::Method::POST,
            "/execute/sync",
            Some(json!({"script": script, "args": []})),
        )
        .await
    }

    /// Polls `script` until it returns something truthy.
    async fn wait_js(&self, script: &str, what: &str) -> Value {
        let start = Instant::now();
        loop {
            let v = self.js(script).await;
            if !(v.is_null() || v == json!(false) || v == json!("")) {
                return v;
            }
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "timed out: {what}"
            );
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    }

    async fn screenshot(&self, name: &str) {
        let b64 = self.call(reqwest::Method::GET, "/screenshot", None).await;
        let png = base64::engine::general_purpose::STANDARD
            .decode(b64.as_str().unwrap())
            .unwrap();
        assert!(png.starts_with(b"\x89PNG"));
        let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("dashboard-{name}.png"));
        std::fs::write(&path, png).unwrap();
        eprintln!("screenshot: {}", path.display());
    }

    async fn close(mut self) {
        let _ = http()
            .delete(format!("{}/session/{}", self.base, self.session))
            .send()
            .await;
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_dashboard_shows_what_the_api_says_in_a_real_browser() {
    let Some(browser) = Browser::start().await else {
        assert!(
            std::env::var_os("MOORFARM_REQUIRE_BROWSER").is_none(),
            "MOORFARM_REQUIRE_BROWSER is set but chromedriver is not installed"
        );
        eprintln!("chromedriver not found: dashboard browser test skipped");
        return;
    };
    let scratch = Scratch::new("dashboard");
    let c = Coordinator::start(&scratch.0, 0, 30);
    let url = c.url.clone();
    let id = create_campaign(&url, &small_spec(3, 4, 20.0)).await;

    // Signed out: the sign-in form; a wrong token is refused.
    browser.go(&format!("{url}/")).await;
    let form = browser
        .js("return document.querySelector('input[name=token]') !== null")
        .await;
    assert_eq!(form, json!(true));
    browser.go(&format!("{url}/?token=wrong")).await;
    assert_eq!(
        browser
            .js("return document.body.innerText.includes('wrong token')")
            .await,
        json!(true)
    );

    // A queued campaign, then live progress while a worker runs it.
    browser.go(&format!("{url}/?token={WORKER_TOKEN}")).await;
    let listed = browser
        .js("return [...document.querySelectorAll('#campaigns tr')].length")
        .await;
    assert_eq!(listed, json!(2), "header + one campaign");
    browser.go(&format!("{url}/campaigns/{id}")).await;
    let mut w = start_worker(&url, &scratch.0.join("w"), 2, true);
    let info = wait_for(&url, id, Duration::from_secs(240), |i| i.counts.done == 31).await;
    assert!(wait_exit(&mut w, Duration::from_secs(60)).success());
    // The page updates itself (every 2 s) to the API's numbers.
    browser
        .wait_js(
            "return document.querySelector('[data-field=done]').textContent === '31'",
            "live done count",
        )
        .await;
    let shown = browser
        .js(
            "const f = n => document.querySelector('[data-field=' + n + ']').textContent; \
             return [f('done'), f('failed'), f('queued'), f('leased'), f('total')]",
        )
        .await;
    let c0 = &info.counts;
    assert_eq!(
        shown,
        json!([
            c0.done.to_string(),
            c0.failed.to_string(),
            c0.queued.to_string(),
            c0.leased.to_string(),
            c0.total().to_string()
        ])
    );
    // The case table (after a reload) lists the API's cases with their status.
    browser.go(&format!("{url}/campaigns/{id}")).await;
    let rows = browser
        .js("return [...document.querySelectorAll('#cases tr[data-case]')].map(r => [+r.dataset.case, r.children[6].textContent, +r.children[7].textContent])")
        .await;
    let cases = all_cases(&url, id).await;
    let expected: Vec<Value> = cases
        .iter()
        .map(|k| json!([k.id, k.status.as_str(), k.attempts]))
        .collect();
    assert_eq!(rows, Value::Array(expected));
    browser.screenshot("campaign").await;
    // Filters: only the LHS cases.
    browser.go(&format!("{url}/campaigns/{id}?kind=lhs")).await;
    let lhs = browser
        .js("return document.querySelectorAll('#cases tr[data-case]').length")
        .await;
    assert_eq!(lhs, json!(4));

    // The trace viewer draws the nine channels.
    let case_id = cases[13].id;
    browser.go(&format!("{url}/cases/{case_id}")).await;
    browser
        .wait_js(
            "return document.getElementById('trace').dataset.ready === '1'",
            "trace charts",
        )
        .await;
    assert_eq!(
        browser
            .js("return document.querySelectorAll('#trace canvas').length")
            .await,
        json!(9)
    );
    // The case names the sea it was simulated in, as the API records it.
    let sea = browser
        .js("return document.getElementById('sea').textContent")
        .await;
    let expected_seed = format!("wave train seed {}.", cases[13].sea_state.seed);
    assert!(
        sea.as_str()
            .is_some_and(|t| t.contains("Sea: JONSWAP") && t.contains(&expected_seed)),
        "{sea}"
    );
    browser.screenshot("trace").await;

    // A short training run: curves, metrics, and the predict form.
    let r = http()
        .post(format!("{url}/v1/campaigns/{id}/training-runs"))
        .bearer_auth(ADMIN_TOKEN)
        .json(&json!({"config": {"epochs": 3, "batch_size": 8, "learning_rate": 0.001}}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201);
    let run = r.json::<Value>().await.unwrap()["id"].as_i64().unwrap();
    browser.go(&format!("{url}/training-runs/{run}")).await;
    browser
        .wait_js(
            "return document.getElementById('run-status').textContent.startsWith('done')",
            "training done",
        )
        .await;
    browser.go(&format!("{url}/training-runs/{run}")).await;
    assert_eq!(
        browser
            .js("return document.querySelectorAll('#metrics tr').length")
            .await,
        json!(9),
        "header + 2 splits × (3 lines + overall)"
    );
    let bytes = trace_bytes(&url, case_id).await;
    let file = scratch.0.join("trace.bin");
    std::fs::write(&file, &bytes).unwrap();
    let input = browser
        .call(
            reqwest::Method::POST,
            "/element",
            Some(json!({"using": "css selector", "value": "#predict-file"})),
        )
        .await;
    let element = input
        .as_object()
        .and_then(|o| o.values().next())
        .and_then(Value::as_str)
        .unwrap()
        .to_owned();
    browser
        .call(
            reqwest::Method::POST,
            &format!("/element/{element}/value"),
            Some(json!({"text": file.display().to_string()})),
        )
        .await;
    browser
        .js("document.querySelector('#predict-form button').click(); return true")
        .await;
    let shown = browser
        .wait_js(
            "return document.getElementById('predict-result').textContent",
            "prediction",
        )
        .await;
    let api: Value = http()
        .post(format!("{url}/v1/models/{run}/predict"))
        .bearer_auth(WORKER_TOKEN)
        .header("content-type", proto::trace::BINARY_MIME)
        .body(bytes)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let expected = (0..3)
        .map(|l| {
            format!(
                "line {}: {:.1} %",
                l + 1,
                api["percent"][l].as_f64().unwrap()
            )
        })
        .collect::<Vec<_>>()
        .join("   ");
    assert_eq!(shown.as_str().unwrap(), expected);
    browser.screenshot("training").await;
    // The report page renders from the store.
    browser.go(&format!("{url}/reports/{run}")).await;
    assert_eq!(
        browser
            .js("return document.querySelectorAll('figure svg').length >= 3")
            .await,
        json!(true)
    );
    browser.close().await;
    c.stop();
}
