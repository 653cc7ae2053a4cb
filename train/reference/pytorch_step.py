"""PyTorch timing of what `cargo bench -p moorfarm-train --bench step` times: one
training step (batch 32 of 9 × 18,001, forward + backward + Adam) and the inference
forward pass, with N threads (default 2, this machine's cores).

    python train/reference/pytorch_step.py [STEPS] [--threads N]
"""

import argparse
import sys
import time

import torch

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from pytorch_table2 import table_2_network  # noqa: E402


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("steps", type=int, nargs="?", default=3)
    p.add_argument("--threads", type=int, default=2)
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(1)
    model = table_2_network(18_001)
    optim = torch.optim.Adam(model.parameters(), lr=0.01, eps=1e-8)
    x = torch.randn(32, 9, 18_001)
    y = torch.rand(32, 3) * 90
    times = []
    for _ in range(a.steps + 1):
        t = time.perf_counter()
        optim.zero_grad()
        loss = ((model(x) - y) ** 2).mean()
        loss.backward()
        optim.step()
        times.append(time.perf_counter() - t)
    fwd = []
    model.eval()
    with torch.no_grad():
        for _ in range(a.steps + 1):
            t = time.perf_counter()
            model(x)
            fwd.append(time.perf_counter() - t)
    step = sum(times[1:]) / a.steps
    f = sum(fwd[1:]) / a.steps
    print(
        f"torch {torch.__version__}, {torch.get_num_threads()} threads: training step {step:.2f} s "
        f"(first {times[0]:.2f}), forward {f:.2f} s (first {fwd[0]:.2f}), mean of {a.steps}"
    )


if __name__ == "__main__":
    main()
