#!/usr/bin/env bash
# `moorsim hydro --mesh` beside Capytaine 3.0 (direct method) on the same OC4 hull
# (`moorsim mesh`: 2,160 panels at the default 2 m, no lid), the same three
# frequencies, six radiation problems and one diffraction problem each, deep water,
# whole processes one after the other in one command: prints both wall times, their
# ratio, and how far the added mass, damping and excitation agree.
#
#   bash sim/reference/compare_bem.sh [REPEATS] [OMEGAS]     (OMEGAS: 0.5,1.0,1.5)
#
# Capytaine is a Python package: it is installed into target/reference-venv if
# missing (the script says so, and stops, where pip cannot reach it). Its first run
# on a machine tabulates its Green function into ~/.cache/capytaine (≈ 18 s here): a
# warm-up run outside the timing does that, as moorsim's timing excludes its build.
# Capytaine is given the mesh without symmetry (a .gdf with ISX = ISY = 0); moorsim
# finds the hull's D3 group itself, which is the comparison the farm cares about.
set -euo pipefail
cd "$(dirname "$0")/../.."
repeats="${1:-3}"
omegas="${2:-0.5,1.0,1.5}"
# shellcheck source=sim/reference/reference_venv.sh
source sim/reference/reference_venv.sh
need_package capytaine capytaine==3.0.0
cargo build -q --release -p moorfarm-sim --bin moorsim
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
IFS=, read -r -a list <<<"$omegas"
# moorsim takes START:STOP:STEP: the list must be evenly spaced.
step=$(python3 -c "import sys; w=[float(x) for x in sys.argv[1:]]; \
d=[b-a for a,b in zip(w,w[1:])] or [1.0]; assert max(d)-min(d)<1e-9, 'OMEGAS must be evenly spaced'; print(d[0])" "${list[@]}")
range="${list[0]}:${list[-1]}:$step"
target/release/moorsim mesh --out "$work/oc4.gdf" >/dev/null
"$venv/bin/python" sim/reference/capytaine_oc4.py "$work/oc4.gdf" "$work/warm.json" --omega "${list[0]}" >/dev/null 2>&1
for k in $(seq 1 "$repeats"); do
    t0=$(now)
    target/release/moorsim hydro --mesh "$work/oc4.gdf" --omega "$range" --depth inf --out "$work/ours" >/dev/null
    t1=$(now)
    "$venv/bin/python" sim/reference/capytaine_oc4.py "$work/oc4.gdf" "$work/capytaine.json" --omega "$omegas" >/dev/null 2>&1
    t2=$(now)
    python3 -c "import sys; t0, t1, t2 = map(float, sys.argv[1:]); \
print(f'moorsim hydro {t1 - t0:.3f} s, Capytaine {t2 - t1:.3f} s: ratio {(t1 - t0) / (t2 - t1):.3f}')" "$t0" "$t1" "$t2"
done
python3 sim/reference/bem_agreement.py "$work/ours" "$work/capytaine.json"
