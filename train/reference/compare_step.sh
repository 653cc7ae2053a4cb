#!/usr/bin/env bash
# One training step of the Table-2 network (batch 32 × 9 × 18,001, forward + backward +
# Adam) in moorfarm (`cargo bench -p moorfarm-train --bench step`: the CPU training
# path `train::native`, and burn's autodiff) beside PyTorch (`pytorch_step.py`, 2
# threads) in one command: prints the means and the ratios.
# On a CPU with AVX-512 it runs both sides a second time held to AVX2 — moorfarm
# without its AVX-512 kernels (`--no-default-features`), PyTorch with
# ATEN_CPU_CAPABILITY=avx2 and ONEDNN_MAX_CPU_ISA=AVX2 — the instruction set of a CPU
# without them (that second build of burn takes minutes the first time).
#
#   bash train/reference/compare_step.sh [STEPS]
#
# PyTorch is a Python package: it is installed into target/reference-venv if missing
# (the script says so, and stops, where pip cannot reach it).
set -euo pipefail
cd "$(dirname "$0")/../.."
steps="${1:-3}"
# shellcheck source=sim/reference/reference_venv.sh
source sim/reference/reference_venv.sh
need_package torch torch==2.15.0
# The bench prints burn's step ("training step, batch 32 × 9 × 18,001, Flex …: 2.09 s
# mean of 3") and the CPU training path's ("training step, batch 32, train::native …:
# 0.527 s mean of 3"); PyTorch prints "… : training step 1.82 s …".
mean_of() {
    sed -n -e "s/^training step, batch 32$1.*: \([0-9.]*\) s mean.*/\1/p" \
        -e 's/.*: training step \([0-9.]*\) s .*/\1/p' | head -1
}
compare() {
    local label="$1" features="$2"
    shift 2
    local bench theirs
    # shellcheck disable=SC2086 # $features is empty or one flag
    bench=$(cargo bench -q -p moorfarm-train --bench step $features -- "$steps")
    theirs=$(env "$@" "$venv/bin/python" train/reference/pytorch_step.py "$steps" --threads 2 |
        mean_of "")
    python3 -c "import sys; n, b, t = map(float, sys.argv[2:]); \
print(f'{sys.argv[1]}: PyTorch {t:.2f} s per step; moorfarm {n:.3f} s (train::native, \
the CPU training path): ratio {n / t:.2f}; burn autodiff {b:.2f} s: ratio {b / t:.2f}')" \
        "$label" "$(mean_of ", train::native" <<<"$bench")" "$(mean_of " ×" <<<"$bench")" "$theirs"
}
compare "every instruction set of this CPU" ""
if grep -q avx512f /proc/cpuinfo; then
    compare "AVX2 only" "--no-default-features" ATEN_CPU_CAPABILITY=avx2 ONEDNN_MAX_CPU_ISA=AVX2
fi
