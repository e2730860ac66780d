"""How the surrogate's error falls with the number of training geometries.

    python benchmarks/surrogate_sizes.py runs/tg --sizes 256,512,1024,1632 --epochs 150

Trains the same network on nested subsets of the training geometries (the validation and
test geometries stay the same) and prints the median / p95 / max relative error on the test
geometries for the 10 lowest |shaft-view frequencies|.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import lightning as L
import torch

from surrogate.data import FrequencyData
from surrogate.model import FrequencySurrogate


def run(data_dir, n_geometries, epochs, hidden=192, layers=4):
    L.seed_everything(0, workers=True)
    dm = FrequencyData(data_dir, n_modes=10, batch_size=1024, max_train_geometries=n_geometries)
    model = FrequencySurrogate(dm.n_inputs, 10, hidden=hidden, layers=layers, lr=3e-3, log_features=dm.log_features)
    trainer = L.Trainer(
        max_epochs=epochs,
        accelerator="cpu",
        deterministic=True,
        logger=False,
        enable_checkpointing=False,
        enable_progress_bar=False,
        enable_model_summary=False,
    )
    t0 = time.perf_counter()
    trainer.fit(model, dm)
    X, Y, _ = dm.parts["test"]
    with torch.no_grad():
        rel = ((model.eval()(X) - Y).abs() / Y).flatten()
    return len(torch.unique(torch.as_tensor(dm.parts["train"][2]))), rel, time.perf_counter() - t0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("data_dir")
    p.add_argument("--sizes", default="256,512,1024,1632")
    p.add_argument("--epochs", type=int, default=150)
    args = p.parse_args(argv)
    print(
        f"{'train geometries':>16} {'median':>9} {'p95':>9} {'max':>9} {'time':>7}"
        f"   (test geometries, 10 modes, {args.epochs} epochs)"
    )
    for n in (int(v) for v in args.sizes.split(",")):
        g, rel, t = run(args.data_dir, n, args.epochs)
        q = torch.quantile(rel, torch.tensor([0.5, 0.95], dtype=rel.dtype))
        print(f"{g:16d} {q[0]:9.2e} {q[1]:9.2e} {rel.max():9.2e} {t:6.0f}s")


if __name__ == "__main__":
    main()
