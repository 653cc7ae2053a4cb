"""Independent reference for moorfarm's training: the paper's Table-2 CNN in PyTorch.

Trains the same network (Conv1d 9→64 k3, ReLU, MaxPool 2, Conv1d 64→128 k3, ReLU,
MaxPool 2, Linear 128·L→3) with the same recipe as `train` (labels in percent,
per-channel standardisation from the training split, Adam with ε = 1e-8, batch 32,
MSE loss, 800/200 grid split, LHS cases only for testing) on a dataset exported from
a campaign:

    coordinator export --db moorfarm.db --campaign 1 --format npz --out data.npz
    python train/reference/pytorch_table2.py data.npz --lr 0.01 --epochs 3

It is not part of the test suite (it needs PyTorch and hours at paper scale); it
answers "does PyTorch do the same with these data?" — e.g. whether the paper's
lr 0.01 trains this network or kills its ReLUs, as it does in burn (BENCHMARKS.md).
Prints one line per epoch and, at the end, MSE/MAE/R² per line on validation and LHS.
"""

import argparse
import time

import numpy as np
import torch
from torch import nn


def table_2_network(samples: int) -> nn.Module:
    length = ((samples - 2) // 2 - 2) // 2
    return nn.Sequential(
        nn.Conv1d(9, 64, 3),
        nn.ReLU(),
        nn.MaxPool1d(2),
        nn.Conv1d(64, 128, 3),
        nn.ReLU(),
        nn.MaxPool1d(2),
        nn.Flatten(),
        nn.Linear(128 * length, 3),
    )


def metrics(pred: np.ndarray, actual: np.ndarray) -> str:
    err = pred - actual
    mse = (err**2).mean(axis=0)
    mae = np.abs(err).mean(axis=0)
    r2 = 1 - (err**2).sum(axis=0) / ((actual - actual.mean(axis=0)) ** 2).sum(axis=0)
    return " ".join(
        f"L{k + 1}: MSE {mse[k]:.3f} MAE {mae[k]:.3f} R² {r2[k]:.4f}" for k in range(3)
    )


def predict(model: nn.Module, x: torch.Tensor, batch: int) -> np.ndarray:
    model.eval()
    with torch.no_grad():
        out = [model(x[i : i + batch]) for i in range(0, len(x), batch)]
    model.train()
    return torch.cat(out).numpy()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("npz")
    p.add_argument("--lr", type=float, default=0.01)
    p.add_argument("--epochs", type=int, default=3)
    p.add_argument("--batch", type=int, default=32)
    p.add_argument("--validation", type=int, default=200)
    p.add_argument("--seed", type=int, default=2024)
    p.add_argument("--threads", type=int, default=2)
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    rng = np.random.default_rng(a.seed)

    z = np.load(a.npz)
    traces, labels = z["traces"], z["labels"].astype(np.float32) * 100.0
    kind = z["kind"]
    grid = np.flatnonzero(kind == "grid")
    lhs = np.flatnonzero(kind == "lhs")
    order = rng.permutation(grid)
    val, train = order[: a.validation], order[a.validation :]
    mean = traces[train].mean(axis=(0, 2), keepdims=True)
    std = traces[train].std(axis=(0, 2), keepdims=True)
    x = torch.from_numpy(((traces - mean) / std).astype(np.float32))
    y = torch.from_numpy(labels)
    samples = traces.shape[2]
    del traces

    model = table_2_network(samples)
    print(f"{sum(q.numel() for q in model.parameters()):,} parameters, torch {torch.__version__}")
    optim = torch.optim.Adam(model.parameters(), lr=a.lr, eps=1e-8)
    loss_fn = nn.MSELoss()
    for epoch in range(1, a.epochs + 1):
        start = time.time()
        perm = rng.permutation(train)
        losses = []
        for i in range(0, len(perm), a.batch):
            idx = torch.from_numpy(perm[i : i + a.batch])
            optim.zero_grad()
            loss = loss_fn(model(x[idx]), y[idx])
            loss.backward()
            optim.step()
            losses.append(loss.item())
        pv = predict(model, x[torch.from_numpy(val)], a.batch)
        val_mse = float(((pv - labels[val]) ** 2).mean())
        print(
            f"epoch {epoch}: train {np.mean(losses):.3f} validation {val_mse:.3f} %² "
            f"(first batch {losses[0]:.1f}, last {losses[-1]:.3f}; {time.time() - start:.0f} s)",
            flush=True,
        )
    print("validation:", metrics(predict(model, x[torch.from_numpy(val)], a.batch), labels[val]))
    if len(lhs):
        print("LHS test:  ", metrics(predict(model, x[torch.from_numpy(lhs)], a.batch), labels[lhs]))


if __name__ == "__main__":
    main()
