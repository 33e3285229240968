#!/usr/bin/python3
"""A GTRS scorer trained in PyTorch, served from Python: a TorchScript
module with GTRS Bench's scorer signature (planner/gtrs/scorer.h)

    forward(images [B, 3, H, W], status [B, 8], candidates [B, N, 120]) -> logits [B, N, 9]

(NC, DAC, DDC, TLC, EP, TTC, LK, HC, imitation) scores the vocabulary on
the front view; GTRS's selection formula picks the plan. It makes the
built-in `gtrs-dense --checkpoint SCORER.pt` planner's choices: the same
inputs (view as float in [0, 1] channels first, status = one-hot driving
command then vx, vy, ax, ay, the vocabulary as float32) and the same
formula, evaluated with libm through Python's math module in the C++
code's order. Needs Debian's python3-torch.

    gtrs-bench run --suite ... --planner external --planner-cmd \\
        "python3 python/examples/torchscript_scorer_planner.py --scorer SCORER.pt"
"""
import argparse
import math
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "build", "python"))
from gtrs_bench.planner_server import Planner, images, serve  # noqa: E402

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
# GTRS's selection weights: imitation, TLC, NC, DAC, DDC, w, TTC, EP, LK, HC.
VARIANTS = {
    "hydra-mdp": (0.03, 0.1, 0.1, 0.9, 0.2, 6.0, 7.0, 7.0, 3.0, 0.0),
    "gtrs-dense": (0.01, 0.1, 0.5, 0.5, 0.5, 3.0, 5.0, 5.0, 2.0, 0.0),
    "gtrs-aug": (0.02, 0.1, 0.5, 0.5, 0.3, 6.0, 5.0, 5.0, 2.0, 1.0),
}
NC, DAC, DDC, TLC, EP, TTC, LK, HC, IMITATION = range(9)


def log_sigmoid(x):
    return -math.log1p(math.exp(-x)) if x >= 0 else x - math.log1p(math.exp(x))


def sigmoid(x):
    return 1.0 / (1.0 + math.exp(-x))


def best(logits, weights):
    """The first candidate of the highest selection score (selection.cc)."""
    wi, wtlc, wnc, wdac, wddc, w, wttc, wep, wlk, whc = weights
    rows = logits.astype(np.float64).tolist()
    top = max(r[IMITATION] for r in rows)
    total = 0.0
    for r in rows:
        total += math.exp(r[IMITATION] - top)
    log_z = top + math.log(total)
    pick, pick_score = 0, -math.inf
    for i, r in enumerate(rows):
        hard = (wtlc * log_sigmoid(r[TLC]) + wnc * log_sigmoid(r[NC]) + wdac * log_sigmoid(r[DAC])
                + wddc * log_sigmoid(r[DDC]))
        soft = wttc * sigmoid(r[TTC]) + wep * sigmoid(r[EP]) + wlk * sigmoid(r[LK])
        if whc != 0.0:
            soft += whc * sigmoid(r[HC])
        score = wi * (r[IMITATION] - log_z) + hard + w * math.log(soft)
        if score > pick_score:
            pick, pick_score = i, score
    return pick


class TorchScriptScorer(Planner):
    name = "torchscript-scorer"
    version = "1"
    needs_cameras = True
    needs_map = False  # it looks at its camera and the ego's status

    def __init__(self, scorer, vocab, variant):
        torch.set_num_threads(1)
        self.module = torch.jit.load(scorer)
        self.module.eval()
        self.vocab = np.load(vocab).astype(np.float32)  # (N, 40, 3)
        self.candidates = torch.from_numpy(self.vocab.reshape(1, -1, 120))
        self.weights = VARIANTS[variant]
        self.name = f"torchscript-scorer:{os.path.basename(scorer)}"

    def plan(self, request):
        front, _ = images(request)
        if front is None:
            raise ValueError("no front view in the request")
        image = torch.from_numpy(front.astype(np.float32).transpose(2, 0, 1).copy()) * (1.0 / 255.0)
        status = np.zeros(8, dtype=np.float32)
        status[min(max(int(request.driving_command), 0), 3)] = 1.0
        status[4:] = (request.ego.vx, request.ego.vy, request.ego.ax, request.ego.ay)
        with torch.no_grad():
            logits = self.module(image.unsqueeze(0), torch.from_numpy(status).unsqueeze(0),
                                 self.candidates)[0]
        i = best(logits.numpy(), self.weights)
        return self.vocab[i].astype(np.float64), logits[:, IMITATION].numpy()


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scorer", required=True, help="a TorchScript scorer (.pt)")
    ap.add_argument("--vocab", default=os.path.join(ROOT, "data/vocab/train_8192.npy"))
    ap.add_argument("--variant", default="gtrs-dense", choices=sorted(VARIANTS))
    args, _ = ap.parse_known_args()
    serve(TorchScriptScorer(args.scorer, args.vocab, args.variant))
