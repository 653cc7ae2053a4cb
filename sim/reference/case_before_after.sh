#!/usr/bin/env bash
# A time-domain case before and after an engine change: builds `moorsim` at REV (its own
# git worktree and target folder under target/, kept for the next run), runs both on
# the same cases — three seas and damage states, 900 s each, their databases cached
# outside the timing — and prints, per case, both wall times, their ratio and the
# largest difference of every channel (absolute, and relative to the channel's
# standard deviation after the 60 s start-up), with the RMS difference.
#
#   bash sim/reference/case_before_after.sh [REV] [REPEATS]
#
# REV defaults to 05aa2ad, the engine before the lines' implicit damping, the
# radiation memory's contiguous convolution and the block sums of wave components.
# The yardstick for the differences: the 20-segment discretisation changes the line
# tension by 5.4 % RMS of its standard deviation (BENCHMARKS.md, convergence study).
set -euo pipefail
cd "$(dirname "$0")/../.."
rev="${1:-05aa2ad}"
repeats="${2:-3}"
src=target/before-src
if [ ! -d "$src" ] || [ "$(git -C "$src" rev-parse HEAD)" != "$(git rev-parse "$rev")" ]; then
    git worktree remove --force "$src" 2>/dev/null || rm -rf "$src"
    git worktree prune
    git worktree add --detach "$src" "$rev" >/dev/null
fi
echo "building moorsim at $rev (target/before) and at the working tree"
(cd "$src" && cargo build -q --release -p moorfarm-sim --bin moorsim --target-dir ../before)
cargo build -q --release -p moorfarm-sim --bin moorsim
before=target/before/release/moorsim
after=target/release/moorsim
cache=target/reference-cache
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cases=(
    "default sea, intact|--hs 6 --tp 10 --reductions 0,0,0"
    "Hs 2.5 m Tp 7 s, lines 20/50/0 %|--hs 2.5 --tp 7 --reductions 0.2,0.5,0 --seed 7"
    "Hs 9 m Tp 13 s at 30°, 0.5 m/s current, line 3 80 %|--hs 9 --tp 13 --heading 30 --current 0.5 --current-heading 10 --reductions 0,0,0.8 --seed 11"
)
for entry in "${cases[@]}"; do
    name="${entry%%|*}"
    read -r -a flags <<<"${entry#*|}"
    for bin in "$before" "$after"; do
        "$bin" case "${flags[@]}" --duration 20 --cache-dir "$cache" --out "$work/warm.csv" >/dev/null
    done
    best_before=inf best_after=inf
    for _ in $(seq 1 "$repeats"); do
        t0=$(date +%s.%N)
        "$before" case "${flags[@]}" --cache-dir "$cache" --out "$work/before.csv" >/dev/null
        t1=$(date +%s.%N)
        "$after" case "${flags[@]}" --cache-dir "$cache" --out "$work/after.csv" >/dev/null
        t2=$(date +%s.%N)
        best_before=$(python3 -c "print(min(float('$best_before'), $t1 - $t0))")
        best_after=$(python3 -c "print(min(float('$best_after'), $t2 - $t1))")
    done
    python3 - "$name" "$best_before" "$best_after" "$work/before.csv" "$work/after.csv" <<'PY'
import csv, math, sys
name, tb, ta, pb, pa = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4], sys.argv[5]
rows_b, rows_a = list(csv.DictReader(open(pb))), list(csv.DictReader(open(pa)))
print(f"\n{name}: before {tb:.3f} s, after {ta:.3f} s (best of runs): ratio {ta / tb:.3f}")
units = {"surge": "m", "sway": "m", "heave": "m", "roll": "rad", "pitch": "rad", "yaw": "rad",
         "T1": "N", "T2": "N", "T3": "N"}
for ch, unit in units.items():
    b = [float(r[ch]) for r in rows_b]
    a = [float(r[ch]) for r in rows_a]
    late = [i for i, r in enumerate(rows_b) if float(r["t"]) >= 60.0]
    mean = sum(b[i] for i in late) / len(late)
    sd = math.sqrt(sum((b[i] - mean) ** 2 for i in late) / len(late))
    worst = max(abs(a[i] - b[i]) for i in range(len(b)))
    rms = math.sqrt(sum((a[i] - b[i]) ** 2 for i in late) / len(late))
    rel = f"{100 * worst / sd:6.3f} % of SD, RMS {100 * rms / sd:6.3f} %" if sd > 1e-9 else "(no motion in this channel)"
    print(f"  {ch:>5}: largest difference {worst:10.4g} {unit:>3} = {rel}")
PY
done
