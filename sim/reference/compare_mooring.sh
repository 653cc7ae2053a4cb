#!/usr/bin/env bash
# `moorsim mooring` beside MoorDyn 2.7.2 on the same 200 s of prescribed surge of the
# OC4 lines (3 × 20 segments), whole processes, one after the other in one command:
# prints both wall times, their ratio and how far the fairlead tensions agree (mean,
# and the RMS difference over the standard deviation after the first 60 s). Then a
# whole 900 s default case (`moorsim case`, its hydrodynamic database cached by a
# first run outside the timing) against the same MoorDyn run: the ratio the farm's
# cost is measured by.
#
#   bash sim/reference/compare_mooring.sh [REPEATS]
#
# MoorDyn is a Python package: it is installed into target/reference-venv if missing
# (the script says so, and stops, where pip cannot reach it).
set -euo pipefail
cd "$(dirname "$0")/../.."
repeats="${1:-3}"
# shellcheck source=sim/reference/reference_venv.sh
source sim/reference/reference_venv.sh
need_package moordyn moordyn==2.7.2
cargo build -q --release -p moorfarm-sim --bin moorsim
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
cache=target/reference-cache
target/release/moorsim case --duration 20 --cache-dir "$cache" --out "$work/warm.bin" >/dev/null
for k in $(seq 1 "$repeats"); do
    t0=$(now)
    target/release/moorsim mooring --duration 200 --segments 20 --out "$work/moorsim.csv" >/dev/null
    t1=$(now)
    "$venv/bin/python" sim/reference/moordyn_surge.py "$work/moordyn.csv" --duration 200 >/dev/null 2>&1
    t2=$(now)
    target/release/moorsim case --cache-dir "$cache" --out "$work/case.bin" >/dev/null
    t3=$(now)
    python3 - "$t0" "$t1" "$t2" "$t3" <<'PY'
import sys
t0, t1, t2, t3 = map(float, sys.argv[1:])
ours, ref, case = t1 - t0, t2 - t1, t3 - t2
print(f"moorsim mooring {ours:.3f} s, MoorDyn {ref:.3f} s: ratio {ours / ref:.3f}; "
      f"moorsim case (900 s) {case:.3f} s: ratio {case / ref:.3f}")
PY
done
python3 - "$work/moorsim.csv" "$work/moordyn.csv" <<'PY'
import csv, math, sys
def read(path):
    return {round(float(r["t"]), 3): [float(r[f"T{i}"]) for i in (1, 2, 3)]
            for r in csv.DictReader(open(path))}
ours, ref = read(sys.argv[1]), read(sys.argv[2])
times = [t for t in ours if t >= 60.0 and t in ref]
for line in range(3):
    a = [ours[t][line] for t in times]
    b = [ref[t][line] for t in times]
    mean_a, mean_b = sum(a) / len(a), sum(b) / len(b)
    sd = math.sqrt(sum((x - mean_b) ** 2 for x in b) / len(b))
    rms = math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)) / len(a))
    print(f"line {line + 1}: mean tension {mean_a / 1e3:.1f} kN vs {mean_b / 1e3:.1f} kN "
          f"({100 * (mean_a / mean_b - 1):+.2f} %), RMS difference {100 * rms / sd:.1f} % of MoorDyn's SD")
PY
