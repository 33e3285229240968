#!/usr/bin/python3
"""Writes tests/fixtures/vocab/*.npy: small vocabularies saved by NumPy for
tests/planner/gtrs/vocabulary_test.cc.

Regenerate (from the repository root, with Debian's numpy, not a pyenv python):

    /usr/bin/python3 tools/make_vocab_fixtures.py

The values use only +, -, * and / on float64 (correctly rounded in NumPy and
C++ alike), so the C++ test recomputes them bit for bit and checks that
WriteVocabulary reproduces np.save's bytes. The script also prints the
VocabularyHash of each file and of data/vocab/gtrs_8192.npy, which the test
holds as constants.
"""

import hashlib
import os

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
OUT_DIR = os.path.join(ROOT, "tests", "fixtures", "vocab")


def vocabulary_hash(array):
    """VocabularyHash: sha256 of str(shape) then the float32 little-endian values."""
    a = np.ascontiguousarray(array, dtype="<f4")
    return hashlib.sha256(str(a.shape).encode() + a.tobytes()).hexdigest()


def curves():
    """Three constant-curvature trajectories: right turn, straight, left turn.

    m = 0, 1, 2: speed 8 + m m/s, curvature 0.02 * (m - 1) 1/m, poses at
    t = 0.1 ... 4.0 s: x = v t, y = 0.5 kappa x x, heading = kappa x.
    """
    m = np.arange(3, dtype=np.float64).reshape(3, 1)
    t = np.arange(1, 41, dtype=np.float64).reshape(1, 40) * 0.1
    v = 8.0 + m
    kappa = 0.02 * (m - 1.0)
    x = v * t
    y = 0.5 * kappa * x * x
    heading = kappa * x
    return np.stack([x, y, heading], axis=-1).astype(np.float32)


def main():
    os.makedirs(OUT_DIR, exist_ok=True)
    files = {}

    files["curves_3x40x3.npy"] = curves()
    # float64 values that float32 cannot hold exactly: value[i] = i / 7 - 3.
    files["f64_2x40x3.npy"] = (np.arange(2 * 40 * 3, dtype=np.float64) / 7.0 - 3.0).reshape(2, 40, 3)

    for name, array in files.items():
        np.save(os.path.join(OUT_DIR, name), array, allow_pickle=False)
        print(name, array.dtype, array.shape, vocabulary_hash(array))

    shipped = np.load(os.path.join(ROOT, "data", "vocab", "gtrs_8192.npy"))
    print("data/vocab/gtrs_8192.npy", shipped.dtype, shipped.shape, vocabulary_hash(shipped))


if __name__ == "__main__":
    main()
