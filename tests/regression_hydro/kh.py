#!/usr/bin/env python3
"""Kelvin-Helmholtz instability, McNally et al. (2012) set-up (numerics.md 8.3), 2D SPH.

ICs: ``ics/make_ics.py kh --n N`` (periodic unit square, rho 1 | 2, shear +-0.5 with the
smoothed profile of width 0.025, P = 2.5, v_y = 0.01 sin(4 pi x), equal masses). Runs to
``--t-end`` with a snapshot every ``--dt-snap`` on every rank count of ``--ranks`` and
measures with scripts/check_kh.py the McNally mode amplitude M(t):

* growth time 1/sigma of the fit ln M = a + sigma t over ``--fit-window`` against the linear
  growth time ~0.7 (numerics.md 8.3; GIZMO guide) -> ``--growth-time-range``;
* with ``--reference`` a (t, M) table of a higher-resolution gadfly run (the McNally Pencil
  Code curve is not available here) -> ``--max-reference-error``;
* mixing: the mass fraction in cells (32 x 32) whose particles came from both phases (dense
  fraction by ID between 0.1 and 0.9; the phase of a particle is fixed by its initial y), at
  t_end -> ``--min-mixed``;
* conservation (masses bitwise, momentum / (M * 0.5) to round-off, energy < 1e-3) and rank
  agreement (M(t) at every snapshot and the growth time to 1e-4; particles to 1e-8).
"""

from __future__ import annotations

import json
import os

import numpy as np

from hydro_common import (Checker, assert_particle_agreement, assert_rank_agreement,
                          check_conservation, conservation, executable, hydro_parser,
                          load_checker, make_ics, run_case, run_params)
from gadfly_testlib import setup_paths


def mixed_fraction(snap: str, dense_ids: set, cells: int = 32) -> float:
    from gadfly_py.snapshot import read_snapshot
    g = read_snapshot(snap).gas
    x = np.asarray(g["Coordinates"])[:, :2] % 1.0
    ids = np.asarray(g["ParticleIDs"])
    m = np.asarray(g["Masses"])
    dense = np.fromiter((i in dense_ids for i in ids.tolist()), bool, len(ids))
    c = (np.minimum((x * cells).astype(int), cells - 1) @ np.array([cells, 1]))
    tot = np.bincount(c, weights=m, minlength=cells * cells)
    den = np.bincount(c, weights=m * dense, minlength=cells * cells)
    f = np.where(tot > 0, den / np.where(tot > 0, tot, 1), 0)
    mixed = (f > 0.1) & (f < 0.9)
    return float(np.sum(tot[mixed]) / np.sum(tot))


def main() -> None:
    ap = hydro_parser(__doc__.splitlines()[1])
    ap.add_argument("--n", type=int, default=64)
    ap.add_argument("--t-end", type=float, default=1.5)
    ap.add_argument("--dt-snap", type=float, default=0.1)
    ap.add_argument("--fit-window", type=float, nargs=2, default=(0.2, 1.2))
    ap.add_argument("--param", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--growth-time-range", type=float, nargs=2, metavar=("LO", "HI"))
    ap.add_argument("--reference", default="")
    ap.add_argument("--max-reference-error", type=float)
    ap.add_argument("--write-reference", default="")
    ap.add_argument("--min-mixed", type=float)
    ap.add_argument("--max-energy", type=float, default=1e-3)
    ap.add_argument("--summary", default="")
    args = ap.parse_args()
    setup_paths(args.source_dir)
    exe = executable(args, 2)
    ck = load_checker(args.source_dir, "check_kh")
    work = os.path.abspath(args.workdir)
    os.makedirs(work, exist_ok=True)
    extra = dict(kv.split("=", 1) for kv in args.param)
    tag0 = f"kh2d_n{args.n}"
    chk = Checker(tag0)
    ic = os.path.join(work, "ics")
    make_ics(args.source_dir, "kh", ic, "--n", str(args.n))
    import h5py
    with h5py.File(ic + ".hdf5", "r") as f:
        y0 = f["PartType0/Coordinates"][:, 1]
        dense_ids = set(f["PartType0/ParticleIDs"][:][np.abs(y0 - 0.5) < 0.25].tolist())
    p = run_params(ic, "", args.t_end, args.dt_snap, 0.0, args.dt_snap, **extra)
    by_rank, snaps = {}, {}
    for np_ in args.ranks:
        run = run_case(args, exe, np_, work, f"np{np_}", p)
        plot = None
        if args.plot_dir and np_ == args.ranks[0]:
            os.makedirs(args.plot_dir, exist_ok=True)
            plot = os.path.join(args.plot_dir, f"{tag0}.png")
        res = ck.check(run["out"], fit_window=tuple(args.fit_window),
                       reference_time=0.7, reference_table=args.reference or None,
                       plot_path=plot,
                       write_reference=args.write_reference if np_ == args.ranks[0] else None)
        m = dict(res.measured)
        t, M = res.series["t"], res.series["M"]
        for ti, Mi in zip(t, M):
            m[f"M@{ti:.2f}"] = float(Mi)
        from gadfly_py.snapshot import find_snapshots
        last = find_snapshots(run["out"], "snap")[-1]
        m["mixed"] = mixed_fraction(last, dense_ids)
        m["mixed0"] = mixed_fraction(find_snapshots(run["out"], "snap")[0], dense_ids)
        m.update(conservation(run["out"], ic, v_typ=0.5, snap=last))
        m.update({k: run[k] for k in ("steps", "updates", "woken", "wall")})
        print(f"  measured np{np_}: growth_time={m.get('growth_time', float('nan')):.4g} "
              f"M(t_end)/M(0)={M[-1] / M[0]:.4g} mixed={m['mixed']:.4g} (t=0: {m['mixed0']:.4g})"
              f" energy_rel={m['energy_rel']:.3e} momentum_rel={m['momentum_rel']:.2e}")
        print("  M(t): " + " ".join(f"{a:.2f}:{b:.4g}" for a, b in zip(t, M)))
        check_conservation(chk, f"np{np_}", m, args.max_energy)
        by_rank[np_], snaps[np_] = m, last
    m = by_rank[args.ranks[0]]
    keys = [k for k in m if k.startswith("M@")] + ["growth_time", "mixed"]
    assert_rank_agreement(chk, tag0, by_rank, keys, args.rank_rtol)
    assert_particle_agreement(chk, tag0, snaps, args.particle_rtol)
    if args.growth_time_range:
        lo, hi = args.growth_time_range
        gt = m.get("growth_time", float("nan"))
        chk.check(lo <= gt <= hi, f"growth time 1/sigma over t in {list(args.fit_window)} = "
                                  f"{gt:.4g} in [{lo}, {hi}] (linear growth ~0.7)")
    if args.max_reference_error is not None:
        chk.check(m.get("ref_max_rel", float("inf")) <= args.max_reference_error,
                  f"max |M/M_ref - 1| up to t = 1.5: {m.get('ref_max_rel', float('nan')):.4g}"
                  f" <= {args.max_reference_error}")
    if args.min_mixed is not None:
        chk.check(m["mixed"] >= args.min_mixed,
                  f"mixed mass fraction at t_end {m['mixed']:.4g} >= {args.min_mixed}")
    if args.summary:
        with open(args.summary, "w") as f:
            json.dump({"case": tag0, **{k: v for k, v in m.items()}}, f, indent=1,
                      default=float)
    chk.finish()


if __name__ == "__main__":
    main()
