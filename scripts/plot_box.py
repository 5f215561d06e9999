#!/usr/bin/env python3
"""Projections of a cosmological box (dark matter and gas) and the gas's temperature-density plane.

Mass in cells of a 2D grid along one axis (periodic, nearest cell), shown as log10 of the
projected density over its mean, for dark matter (PartType1) and gas (PartType0), and the gas
temperature against rho / rho_bar. T from u with GADGET-4's primordial gas (X = 0.76): the mean
molecular weight of a neutral gas (1.22) below 1e4 K, of a fully ionised one (0.588) above.

    python3 scripts/plot_box.py run/cosmo_gas/output/snapshot_004.hdf5 -o box.png [--axis 2]
"""

from __future__ import annotations

import argparse
import sys

import h5py
import numpy as np

import gadfly_py.cosmology  # noqa: F401  (puts ics/ on sys.path for gadfly_ics)
from gadfly_ics.cosmo import K_BOLTZMANN_CGS as K_B
from gadfly_ics.cosmo import PROTON_MASS_CGS as M_P
from gadfly_ics.cosmo import mean_molecular_weight
from gadfly_py.plot import plt, save_figure

# The ICs' primordial gas (GADGET-4): neutral below 1e4 K, fully ionised above.
MU_NEUTRAL, MU_IONISED = mean_molecular_weight(0.0), mean_molecular_weight(1e5)


def temperature(u_internal: np.ndarray, velocity_unit_cm_s: float, gamma: float) -> np.ndarray:
    """T in K from u in code units (velocity unit squared), neutral or ionised mu."""
    t_over_mu = (gamma - 1) * u_internal * velocity_unit_cm_s ** 2 * M_P / K_B
    t = t_over_mu * MU_NEUTRAL
    return np.where(t > 1e4, t_over_mu * MU_IONISED, t)


def projection(pos: np.ndarray, mass: np.ndarray, box: float, axis: int, n: int) -> np.ndarray:
    """Projected mass per cell over its mean."""
    a, b = [d for d in range(3) if d != axis]
    grid, _, _ = np.histogram2d(np.mod(pos[:, a], box), np.mod(pos[:, b], box), bins=n,
                                range=[[0, box], [0, box]], weights=mass)
    return grid / grid.mean()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("snapshot")
    ap.add_argument("-o", "--output", default="box.png")
    ap.add_argument("--axis", type=int, default=2, choices=(0, 1, 2))
    ap.add_argument("--cells", type=int, default=128, help="projection cells per side")
    ap.add_argument("--gamma", type=float, default=5.0 / 3.0)
    args = ap.parse_args()
    with h5py.File(args.snapshot, "r") as f:
        h = f["Header"].attrs
        box, z = float(h["BoxSize"]), float(h["Redshift"])
        vel_unit = float(f["Parameters"].attrs.get("UnitVelocity_in_cm_per_s", 1e5)) \
            if "Parameters" in f else 1e5
        parts = {t: (f[f"PartType{t}/Coordinates"][:], f[f"PartType{t}/Masses"][:])
                 for t in (0, 1) if f"PartType{t}" in f}
        gas = None
        if "PartType0" in f:
            g = f["PartType0"]
            rho = g["Density"][:]
            gas = (rho / (np.sum(g["Masses"][:]) / box ** 3),
                   temperature(g["InternalEnergy"][:], vel_unit, args.gamma))
    if not parts:
        sys.exit(f"{args.snapshot}: no PartType0 or PartType1")
    panels = len(parts) + (gas is not None)
    fig, axes = plt.subplots(1, panels, figsize=(4.2 * panels, 4))
    axes = np.atleast_1d(axes)
    for ax, (t, (pos, mass)) in zip(axes, sorted(parts.items(), reverse=True)):
        img = np.log10(np.maximum(projection(pos, mass, box, args.axis, args.cells), 1e-2))
        im = ax.imshow(img.T, origin="lower", extent=[0, box, 0, box], cmap="magma")
        ax.set_title(f"{'gas' if t == 0 else 'dark matter'}, z = {z:.2f}")
        fig.colorbar(im, ax=ax, label="log10 projected density / mean", shrink=0.8)
    if gas is not None:
        ax = axes[-1]
        ax.hist2d(np.log10(gas[0]), np.log10(gas[1]), bins=80, cmap="viridis", cmin=1)
        ax.set_xlabel("log10 rho / rho_bar")
        ax.set_ylabel("log10 T / K")
        ax.set_title("gas")
    fig.tight_layout()
    print(f"wrote {save_figure(fig, args.output)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
