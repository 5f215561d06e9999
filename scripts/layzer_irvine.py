#!/usr/bin/env python3
"""Layzer-Irvine energy budget of a comoving run from its energy.txt (and its log).

The residual R(a) of the integrated cosmic energy equation (gadfly_py/layzer_irvine.py), per
statistics entry, in units of a |W_s| (the potential energy structure added) and of int K da.

    python3 scripts/layzer_irvine.py run/cosmo/output/energy.txt [--log gadfly.log]
        [--gamma 5/3] [--plot li.png]
"""

from __future__ import annotations

import argparse
import sys
from fractions import Fraction

import numpy as np

from gadfly_py.layzer_irvine import budget, read_energy, read_sources


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("energy", help="energy.txt of a comoving run")
    ap.add_argument("--log", help="the run's log (stdout): entropy switch and floor energies")
    ap.add_argument("--gamma", default="5/3", help="adiabatic index (default 5/3)")
    ap.add_argument("--plot", help="write a plot of the terms and the residual")
    args = ap.parse_args()
    gamma = float(Fraction(args.gamma))
    e = read_energy(args.energy)
    sources = read_sources(args.log) if args.log else np.zeros((0, 2))
    b = budget(e, gamma, sources)
    print("# a  z  K  U  W  a|W_s|  int(K + (3g-4)U)da  int a dS  R  R/(a|W_s|)  R/intK")
    for k in range(len(b["a"])):
        aw, ik = b["aW"][k], b["intK"][k]
        print(f"{b['a'][k]:.5f} {1 / b['a'][k] - 1:8.3f} {b['K'][k]:.4e} {b['U'][k]:.4e} "
              f"{b['W'][k]:.4e} {aw:.4e} {ik:.4e} {b['added'][k]:.4e} {b['R'][k]:+.4e} "
              f"{b['R'][k] / aw if aw > 0 else 0:+.3e} {b['R'][k] / ik if ik > 0 else 0:+.3e}")
    last = len(b["a"]) - 1
    print(f"Layzer-Irvine at a = {b['a'][last]:.4g}: R / (a |W_s|) = "
          f"{b['R'][last] / b['aW'][last]:+.3e}, R / int K da = {b['R'][last] / b['intK'][last]:+.3e}"
          f", largest |R| / (a |W_s|) after a = 2 a0: "
          f"{np.max(np.abs(b['R'] / np.where(b['aW'] > 0, b['aW'], np.inf))[b['a'] >= 2 * b['a'][0]]):.3e}")
    if args.plot:
        from gadfly_py.plot import plt, save_figure

        fig, ax = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
        ax[0].loglog(b["a"], b["a"] * b["K"], label="a K")
        if np.any(b["U"] > 0):
            ax[0].loglog(b["a"], b["a"] * b["U"], label="a U")
        ax[0].loglog(b["a"], b["aW"], label="a |W - W_lattice|")
        ax[0].loglog(b["a"], b["intK"], label="int (K + (3g-4) U) da")
        ax[0].legend()
        ax[0].set_ylabel("energy x a (code units)")
        ax[1].semilogx(b["a"], b["R"] / np.where(b["aW"] > 0, b["aW"], np.nan))
        ax[1].axhline(0, color="k", lw=0.5)
        ax[1].set_xlabel("a")
        ax[1].set_ylabel("R / (a |W_s|)")
        fig.tight_layout()
        save_figure(fig, args.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
