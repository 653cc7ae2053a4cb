#!/usr/bin/env bash
# Times the epochs of a training run under `coordinator serve`, on a scratch copy of a
# campaign database: the copy's interrupted ("running") training run RUN resumes at
# start, trains EPOCHS epochs, and the server is stopped. The original database and
# data folder are not written (the scratch data folder links their traces).
#
#   coordinator/examples/serve_training_epochs.sh COORDINATOR DB DATA_DIR [RUN] [EPOCHS]
#
# e.g. after `coordinator run --preset paper-cpu --cv-folds 0 --out P` stopped with
# Ctrl-C once "training run 1 started" (BENCHMARKS.md, "Training"):
#   coordinator/examples/serve_training_epochs.sh target/release/coordinator \
#       P/moorfarm.db P/moorfarm-data 1 2
# Prints each epoch's seconds (the run's own history) and whether a training process
# outlived the server.
set -euo pipefail
bin=$1 db=$2 data=$3 run=${4:-1} epochs=${5:-2}
port=${PORT:-18080}
scratch=$(mktemp -d)
trap 'kill "$server" 2>/dev/null || true; rm -rf "$scratch"' EXIT
cp "$db" "$scratch/moorfarm.db"
mkdir -p "$scratch/data"
for d in traces hydro-cache; do
    [ -e "$data/$d" ] && ln -s "$(realpath "$data/$d")" "$scratch/data/$d"
done
started=$(date +%s)
"$bin" serve --db "$scratch/moorfarm.db" --data-dir "$scratch/data" \
    --listen "127.0.0.1:$port" >"$scratch/log" 2>&1 &
server=$!
history() {
    python3 - "$scratch/moorfarm.db" "$run" <<'PY'
import json, sqlite3, sys
db = sqlite3.connect(f"file:{sys.argv[1]}?mode=ro", uri=True)
row = db.execute("SELECT history_json FROM training_runs WHERE id = ?", (int(sys.argv[2]),)).fetchone()
h = json.loads(row[0] or "[]") if row else []
print(len(h), " ".join(f"{r['seconds']:.1f}" for r in h))
PY
}
while true; do
    sleep 5
    h=$(history 2>/dev/null || echo 0)
    [ "${h%% *}" -ge "$epochs" ] && break
    kill -0 "$server" 2>/dev/null || { echo "the server exited:"; tail "$scratch/log"; exit 1; }
done
echo "epochs: ${h#* } s (wall $(( $(date +%s) - started )) s, dataset loading included)"
kill -TERM "$server"
wait "$server" || true
sleep 1
if pgrep -f "$bin train-run" >/dev/null; then echo "a training process outlived the server"; exit 1; fi
echo "no training process left"
