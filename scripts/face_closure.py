#!/usr/bin/env python3
"""Face closure of the MFM effective faces (numerics.md 4.4, Hopkins 2015 eq. 18) in one snapshot.

    python3 scripts/face_closure.py run/sod3d/output_mfm/snapshot_000.hdf5 [--x-range 0.9 1.12]

For every particle i the faces A_ij = [w_i W(r, H_i) B_i + w_j W(r, H_j) B_j] (x_j - x_i) of the
3D cubic-spline (M4) MFM build are rebuilt from Coordinates and SmoothingLength (E_i and omega_i
as the gradient and density loops compute them, GIZMO's face weights of numerics.md 4.4), and
the closure sum_j A_ij, which a closed tessellation keeps at 0, is printed per layer of particles
with the same x (lattice planes), in units of the median interior face area: the x component,
|sum_j A_ij| / sum_j |A_ij|, and the x-area of the cut between each layer and the next
(sum over i left, j right of A_ij,x per unit cross-section; 1 everywhere for closed faces).
Uses numpy only; meant for the lattices of the Sod tube (docs/validation.md, "The Sod 3D
target"), O(N^2 / chunk) pair search.
"""

from __future__ import annotations

import argparse

import h5py
import numpy as np


def cubic_spline(q: np.ndarray, H: np.ndarray) -> np.ndarray:
    """3D M4 kernel W(r, H) with support H (the code's convention)."""
    w = np.where(q < 0.5, 1 - 6 * q * q + 6 * q**3, np.where(q < 1, 2 * (1 - q) ** 3, 0.0))
    return 8 / (np.pi * H**3) * w


def pairs_within(x: np.ndarray, H: np.ndarray, L: np.ndarray, chunk: int = 256):
    """All pairs i < j with r < max(H_i, H_j), periodic nearest images."""
    hmax = H.max()
    I, J, DX = [], [], []
    for s in range(0, len(x), chunk):
        d = x[None, :, :] - x[s:s + chunk, None, :]
        d -= L * np.round(d / L)
        r2 = np.einsum("abk,abk->ab", d, d)
        a, b = np.nonzero(r2 < hmax * hmax)
        a = a + s
        keep = (b > a)
        a, b = a[keep], b[keep]
        dd = d[a - s, b]
        r = np.sqrt(r2[a - s, b])
        keep = r < np.maximum(H[a], H[b])
        I.append(a[keep])
        J.append(b[keep])
        DX.append(dd[keep])
    return np.concatenate(I), np.concatenate(J), np.concatenate(DX)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("snapshot")
    ap.add_argument("--x-range", nargs=2, type=float, default=(0.90, 1.12))
    a = ap.parse_args()
    with h5py.File(a.snapshot, "r") as f:
        g = f["PartType0"]
        x = g["Coordinates"][:]
        H = g["SmoothingLength"][:]
        L = np.asarray(f["Parameters"].attrs["BoxSizeSides"], dtype=float)[:3]
    n = len(x)
    x = np.mod(x, L)
    i, j, d = pairs_within(x, H, L)
    r = np.linalg.norm(d, axis=1)
    Wi = np.where(r < H[i], cubic_spline(r / H[i], H[i]), 0.0)
    Wj = np.where(r < H[j], cubic_spline(r / H[j], H[j]), 0.0)
    omega = 8 / (np.pi * H**3) + np.bincount(i, Wi, n) + np.bincount(j, Wj, n)
    V = 1 / omega
    E = np.zeros((n, 3, 3))
    for p in range(3):
        for q in range(3):
            E[:, p, q] = np.bincount(i, Wi * d[:, p] * d[:, q], n) + \
                np.bincount(j, Wj * d[:, p] * d[:, q], n)
    B = np.linalg.inv(E)
    wi, wj = V[i].copy(), V[j].copy()
    switch = np.abs(V[i] - V[j]) / (3 * np.minimum(V[i], V[j])) > 1.25
    w = V[i] * V[j] * (Wi + Wj) / (V[i] * Wi + V[j] * Wj)
    wi[switch] = w[switch]
    wj[switch] = w[switch]
    A = (wi * Wi)[:, None] * np.einsum("nab,nb->na", B[i], d) + \
        (wj * Wj)[:, None] * np.einsum("nab,nb->na", B[j], d)
    S = np.stack([np.bincount(i, A[:, k], n) - np.bincount(j, A[:, k], n) for k in range(3)], 1)
    absA = np.bincount(i, np.linalg.norm(A, axis=1), n) + np.bincount(j, np.linalg.norm(A, axis=1), n)
    layer = np.round(x[:, 0], 6)
    layers, counts = np.unique(layer, return_counts=True)
    cross = L[1] * L[2]
    a0 = cross / counts.max()  # x-face of a particle of the densest layer
    print(f"{n} particles, {len(i)} pairs; sum_j A_x in units of cross-section / particles of "
          f"the densest layer = {a0:.4g}; cut areas in units of the cross-section")
    print(" layer x   particles  V/V_min  sum_j A_x  |sum A|/sum|A|  cut area to the next layer")
    vmin = V.min()
    for k, p in enumerate(layers[:-1]):
        if not (a.x_range[0] < p < a.x_range[1]):
            continue
        m = layer == p
        c = 0.5 * (p + layers[k + 1])  # the cut lies midway to the next layer
        xi, xj = x[i, 0], x[i, 0] + d[:, 0]  # x_j as the nearest image seen from i
        rightward = (xi < c) & (xj > c)
        leftward = (xj < c) & (xi > c)
        flow = np.concatenate([A[rightward, 0], -A[leftward, 0]])  # x-area, left to right
        print(f" {p:.5f}  {m.sum():9d}  {V[m].mean() / vmin:7.3f}  {S[m, 0].mean() / a0:+9.4f}"
              f"  {(np.linalg.norm(S[m], axis=1) / absA[m]).mean():14.4f}  {flow.sum() / cross:12.4f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
