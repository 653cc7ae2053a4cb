#!/usr/bin/env bash
# Regenerates the front page's two images from a quick run (README.md, "What you get"):
#   quick-lhs.svg   the report's Fig. 7 (Latin-hypercube test cases, predicted against
#                   actual), copied from the run's report folder
#   dashboard.png   the dashboard's campaign page at the end of the run, a screenshot
#                   taken through chromedriver (WebDriver over HTTP, Python's standard
#                   library only)
#
#   bash docs/images/regenerate.sh
#
# Needs chromium and chromedriver (Debian: `apt-get install chromium chromium-driver`,
# as .ci/run installs them) and python3. The run (`coordinator run --preset quick
# --cv-folds 0`, under a minute on 2 cores after the build and the database) goes into a temporary folder
# and is removed afterwards.
set -euo pipefail
cd "$(dirname "$0")/../.."
for tool in chromium chromedriver python3; do
    command -v "$tool" >/dev/null || { echo "regenerate.sh needs $tool" >&2; exit 1; }
done
cargo build -q --release --bin coordinator --bin worker
work=$(mktemp -d)
pids=()
cleanup() {
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
    wait 2>/dev/null || true
    rm -rf "$work"
}
trap cleanup EXIT
target/release/coordinator run --preset quick --cv-folds 0 --db "$work/quick.db" \
    --out "$work/out" --keep-serving >"$work/run.log" 2>&1 &
pids+=($!)
echo "quick run in $work (log: $work/run.log) …"
for _ in $(seq 1 1200); do
    [ -f "$work/out/report.html" ] && break
    kill -0 "${pids[0]}" 2>/dev/null || { cat "$work/run.log" >&2; exit 1; }
    sleep 1
done
[ -f "$work/out/report.html" ] || { echo "no report after 20 minutes" >&2; exit 1; }
url=$(grep -o 'http://127\.0\.0\.1:[0-9]*/?token=[0-9a-f]*' "$work/run.log" | head -1)
cp "$work/out/figures/fig7-lhs.svg" docs/images/quick-lhs.svg
port=9515
chromedriver --port="$port" >"$work/chromedriver.log" 2>&1 &
pids+=($!)
sleep 1
python3 - "$url" "$port" docs/images/dashboard.png <<'PY'
import base64, json, sys, time, urllib.request
url, port, out = sys.argv[1], sys.argv[2], sys.argv[3]
base = url.split("/?")[0]
def call(method, path, body=None):
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", method=method,
                                 data=None if body is None else json.dumps(body).encode(),
                                 headers={"Content-Type": "application/json"})
    return json.load(urllib.request.urlopen(req, timeout=60))["value"]
session = call("POST", "/session", {"capabilities": {"alwaysMatch": {
    "goog:chromeOptions": {"args": ["--headless=new", "--no-sandbox", "--disable-gpu",
                                    "--disable-dev-shm-usage", "--window-size=1280,900"]}}}})
sid = session["sessionId"]
try:
    call("POST", f"/session/{sid}/url", {"url": url})       # signs in (session cookie)
    call("POST", f"/session/{sid}/url", {"url": f"{base}/campaigns/1"})
    time.sleep(2)                                              # the charts draw
    png = base64.b64decode(call("GET", f"/session/{sid}/screenshot"))
    open(out, "wb").write(png)
finally:
    call("DELETE", f"/session/{sid}")
print(f"wrote {out} ({len(png)} bytes) and docs/images/quick-lhs.svg")
PY
