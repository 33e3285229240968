#!/usr/bin/python3
"""Writes tests/fixtures/npy/*.npy: small arrays saved by NumPy for core/npy_test.cc.

Regenerate (from the repository root, with Debian's numpy, not a pyenv python):

    /usr/bin/python3 tools/make_npy_fixtures.py

The values are simple closed forms (the C++ test recomputes them), chosen so
float32 ones are exact. Files are written by NumPy itself, so the reader is
tested against real np.save / write_array output; the bad ones (Fortran order,
int32, big-endian) are real NumPy files the reader must reject. Everything is
deterministic and tiny (a few KiB in all).
"""

import os

import numpy as np

OUT_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "fixtures", "npy")


def save(name, array):
    """np.save, the way the vocabularies are written (format 1.0)."""
    np.save(os.path.join(OUT_DIR, name), array, allow_pickle=False)


def write_version(name, array, version):
    with open(os.path.join(OUT_DIR, name), "wb") as f:
        np.lib.format.write_array(f, array, version=version, allow_pickle=False)


def main():
    os.makedirs(OUT_DIR, exist_ok=True)

    # value[i] = (i - 240) * 0.125 over the flat C-order index: exact in float32.
    f32 = ((np.arange(4 * 40 * 3, dtype=np.float64) - 240.0) * 0.125).astype(np.float32)
    save("f32_4x40x3.npy", f32.reshape(4, 40, 3))

    # value[i] = i / 3 - 5: not exact, so float64 precision is really kept.
    f64 = np.arange(2 * 8 * 3, dtype=np.float64) / 3.0 - 5.0
    save("f64_2x8x3.npy", f64.reshape(2, 8, 3))

    # value[i] = i + 0.5, shape (3, 2), in the 4-byte-length formats.
    small = (np.arange(6, dtype=np.float32) + 0.5).reshape(3, 2)
    write_version("f32_3x2_v2.npy", small, (2, 0))
    write_version("f64_3x2_v3.npy", small.astype(np.float64), (3, 0))

    # 1-D, with the non-finite values the reader must pass through.
    save("f64_5.npy", np.array([0.5, -1.5, np.inf, -np.inf, np.nan], dtype=np.float64))

    # 0-d: shape () holds one value.
    save("f64_scalar.npy", np.array(2.5, dtype=np.float64))

    # Zero items: shape (0, 3), no payload.
    save("f32_0x3.npy", np.zeros((0, 3), dtype=np.float32))

    # Files NumPy reads but our reader rejects.
    fortran = np.asfortranarray(np.arange(6, dtype=np.float32).reshape(2, 3))
    assert fortran.flags.f_contiguous and not fortran.flags.c_contiguous
    save("fortran_f32_2x3.npy", fortran)
    save("int32_5.npy", np.arange(5, dtype=np.int32))
    save("big_endian_f4_5.npy", np.arange(5, dtype=">f4"))

    for name in sorted(os.listdir(OUT_DIR)):
        path = os.path.join(OUT_DIR, name)
        print(f"{os.path.relpath(path)}: {os.path.getsize(path)} bytes")


if __name__ == "__main__":
    main()
