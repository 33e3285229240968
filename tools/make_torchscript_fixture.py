#!/usr/bin/env python3
"""Writes two TorchScript modules with the scorer signature GTRS Bench loads
(planner/gtrs/scorer.h),
  forward(images [B, 3, H, W], status [B, 8], candidates [B, N, 120]) -> logits [B, N, 9]:
- tests/fixtures/torchscript/affine_scorer.pt, a closed form the C++ test
  recomputes:
  logits[b, n, k] = 0.01 * (k + 1) * candidates[b, n].sum() + images[b].mean() + status[b, k % 8];
- tests/fixtures/torchscript/mixing_scorer.pt, whose pick depends on the
  view, the status and each candidate's own values (the external-planner
  test serves it from Python against the built-in planner):
  logits[b, n, k] = 4 * sin(candidates[b, n, (13 k) % 120] * images[b, k % 3].mean() * 3
                    + status[b, k % 8] * candidates[b, n, (7 k + 1) % 120] * 0.1).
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


class MixingScorer(torch.nn.Module):
    def forward(self, images: torch.Tensor, status: torch.Tensor, candidates: torch.Tensor) -> torch.Tensor:
        k = torch.arange(9)
        picked = candidates[:, :, torch.remainder(13 * k, 120)]  # B, N, 9
        other = candidates[:, :, torch.remainder(7 * k + 1, 120)]
        channel = images.mean(dim=(2, 3))[:, torch.remainder(k, 3)].unsqueeze(1)  # B, 1, 9
        s = status[:, torch.remainder(k, 8)].unsqueeze(1)
        return 4.0 * torch.sin(picked * channel * 3.0 + s * other * 0.1)


def main():
    out = os.path.join(os.path.dirname(__file__), "..", "tests", "fixtures", "torchscript")
    os.makedirs(out, exist_ok=True)
    torch.jit.script(AffineScorer()).save(os.path.join(out, "affine_scorer.pt"))
    torch.jit.script(MixingScorer()).save(os.path.join(out, "mixing_scorer.pt"))


if __name__ == "__main__":
    main()
