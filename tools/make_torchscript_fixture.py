#!/usr/bin/env python3
"""Writes tests/fixtures/torchscript/affine_scorer.pt: a TorchScript module
with the scorer signature GTRS Bench loads (planner/gtrs/scorer.h),
  forward(images [B, 3, H, W], status [B, 8], candidates [B, N, 120]) -> logits [B, N, 9],
computing a closed form the C++ test recomputes:
  logits[b, n, k] = 0.01 * (k + 1) * candidates[b, n].sum() + images[b].mean() + status[b, k % 8].
Needs Debian's python3-torch: /usr/bin/python3 tools/make_torchscript_fixture.py
"""
import os

import torch


class AffineScorer(torch.nn.Module):
    def forward(self, images: torch.Tensor, status: torch.Tensor, candidates: torch.Tensor) -> torch.Tensor:
        k = torch.arange(9, dtype=torch.float32)
        per_candidate = candidates.sum(dim=2, keepdim=True) * 0.01 * (k + 1.0)  # B, N, 9
        image = images.mean(dim=(1, 2, 3)).view(-1, 1, 1)
        s = status[:, torch.remainder(torch.arange(9), 8)].unsqueeze(1)  # B, 1, 9
        return per_candidate + image + s


def main():
    out = os.path.join(os.path.dirname(__file__), "..", "tests", "fixtures", "torchscript")
    os.makedirs(out, exist_ok=True)
    torch.jit.script(AffineScorer()).save(os.path.join(out, "affine_scorer.pt"))


if __name__ == "__main__":
    main()
