#!/usr/bin/env bash
# Contract test of the coordinator's OpenAPI document: Schemathesis (pinned by
# .ci/run) against a live coordinator that holds a finished campaign and a trained
# model (the smoke preset of `coordinator run`, then kept serving), every operation,
# all four phases, with the checks the document promises: no server error, only
# documented statuses, media types and response schemas.
#
#   tests/contract/schemathesis.sh [COORDINATOR_BINARY]   (default target/debug/coordinator)
#
# Exits non-zero on any failure or schema error; the run's files stay in $WORK_DIR
# when it is set (else a temporary folder, removed).
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${1:-target/debug/coordinator}
work=${WORK_DIR:-$(mktemp -d)}
mkdir -p "$work"
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$bin" run --preset smoke --out "$work/out" --db "$work/farm.db" --workers 2 \
    --listen "127.0.0.1:$port" --keep-serving --quiet >"$work/run.log" 2>&1 &
pid=$!
cleanup() {
    kill -TERM "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
    [ -n "${WORK_DIR:-}" ] || rm -rf "$work"
}
trap cleanup EXIT
# The smoke preset simulates, trains and reports in about a minute, then serves on.
for _ in $(seq 1 900); do
    grep -q "until Ctrl-C" "$work/run.log" && break
    if ! kill -0 "$pid" 2>/dev/null; then
        cat "$work/run.log"
        echo "the coordinator ended before serving" >&2
        exit 1
    fi
    sleep 1
done
grep -q "until Ctrl-C" "$work/run.log" || { cat "$work/run.log"; exit 1; }
admin=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["admin"])' "$work/farm.db.tokens.json")
echo "schemathesis against http://127.0.0.1:$port (smoke campaign and model)"
# One worker: with several, Hypothesis (on CPython 3.11) can fail inside its own
# source inspection ("AST constructor recursion depth mismatch"), a race between
# threads that has nothing to do with the API.
schemathesis run "http://127.0.0.1:$port/openapi.json" \
    --header "Authorization: Bearer $admin" \
    --checks not_a_server_error,status_code_conformance,content_type_conformance,response_schema_conformance \
    --phases examples,coverage,fuzzing,stateful \
    --max-examples "${SCHEMATHESIS_EXAMPLES:-15}" --seed 20261216 --workers 1 \
    --request-timeout 60 --suppress-health-check all
