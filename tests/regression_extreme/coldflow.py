#!/usr/bin/env python3
"""Cold supersonic bulk flow: a uniform periodic box moving at Mach ~1342 (E_kin/E_th = 1e6),
MFM 2D or 3D: the temperature must not rise spuriously and the velocity must stay uniform.

ICs: ``make_ics.py coldflow --dim D --n N --ratio 1e6`` (cubic lattice, rho = 1, |v| = 1
along (1, 0.5[, 0.25]) -- oblique to the lattice --, u0 = 5e-7, c0 = 7.45e-4). The exact
solution is the initial state translated; CourantFac 0.2 and MaxSizeTimestep = t_end let
the CFL step (C dx / c0 = 8.4 for n = 32) set the step, so the flow crosses the box ~8
times per step and a sound wave needs ~5 n steps to cross it.

Two runs per rank count:

* ``control``: MfmDualEnergyEta = 0 (conserved-energy update only), ``--t-end-control``
  (2000: 256 steps for n = 32, 1.5 sound crossings). Asserted: max |u/u0 - 1| <=
  ``--max-du``, max |v - v0| / c0 <= ``--max-dv`` (uniform velocity), energy to round-off;
* ``default``: the default dual-energy switch (MfmDualEnergyEta = 1e-3), ``--t-end-default``.
  The common checks are asserted (finite, positive, mass, momentum; energy bounded by
  ``--max-energy-default``, the measured value + margin, because the dual-energy switch
  fires on every particle). The heating max |u/u0 - 1| and the velocity dispersion are
  measured and written to the summary; the target max |u/u0 - 1| <= ``--max-du`` is
  asserted by the known-failure test extreme.coldflow*.default_heating (CMakeLists.txt):
  the current code heats the gas by ~1 % of u0 per step (docs/extremes.md, "Known
  defects": the dual-energy update is applied pair by pair to the partner particle).
"""

from __future__ import annotations

import numpy as np

from extreme_common import (Checker, base_params, compare_ranks, executable, extreme_parser,
                            ic_path, plot_path, read_energy, run_and_check, setup_paths,
                            write_summary)


def measure(snap: str, info):
    from gadfly_py.snapshot import read_snapshot
    g = read_snapshot(snap).gas
    u = np.asarray(g["InternalEnergy"])
    v = np.asarray(g["Velocities"])
    u0, c0, v0 = float(info["U0"]), float(info["SoundSpeed"]), np.asarray(info["Velocity"])
    return {"max_du_rel": float(np.max(np.abs(u / u0 - 1.0))),
            "median_u_ratio": float(np.median(u / u0)), "max_u_ratio": float(np.max(u / u0)),
            "max_dv_c0": float(np.max(np.linalg.norm(v - v0, axis=1)) / c0),
            "mean_dv_c0": float(np.linalg.norm(np.mean(v, axis=0) - v0) / c0)}


def main() -> None:
    ap = extreme_parser(__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, choices=(2, 3), default=2)
    ap.add_argument("--n", type=int, default=32)
    ap.add_argument("--ratio", type=float, default=1e6)
    ap.add_argument("--t-end-control", type=float, default=2000.0)
    ap.add_argument("--t-end-default", type=float, default=1000.0)
    ap.add_argument("--max-du", type=float, default=1e-6)
    ap.add_argument("--max-dv", type=float, default=1e-6)
    ap.add_argument("--max-energy-default", type=float, default=None)
    ap.add_argument("--skip-default", action="store_true")
    ap.add_argument("--rank-rtol", type=float, default=1e-3)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    exe = executable(args, args.dim)
    tag = f"coldflow{args.dim}d_n{args.n}"
    chk = Checker(tag)
    ic = ic_path(args.source_dir, args.workdir, "ics", "coldflow", "--dim", str(args.dim),
                 "--n", str(args.n), "--ratio", repr(args.ratio))
    import h5py
    with h5py.File(ic + ".hdf5", "r") as f:
        info = dict(f["ICInfo"].attrs)
    chk.figure(f"ICs: u0 = {info['U0']:.4g}, c0 = {info['SoundSpeed']:.4g}, Mach "
               f"{info['Mach']:.5g}, E_kin/E_th = {info['KineticToThermal']:.3g}")
    runs = {"control": {}, "default": {}}
    cases = [("control", args.t_end_control, {"MfmDualEnergyEta": 0.0})]
    if not args.skip_default:
        cases.append(("default", args.t_end_default, {}))
    for case, t_end, extra in cases:
        p = base_params(ic, t_end, n_snap=2, n_stat=40, **extra)
        for np_ in args.ranks:
            name = f"{case}_np{np_}"
            run = run_and_check(args, chk, exe, np_, args.workdir, name, p, ic, v_typ=1.0,
                                max_energy=args.max_energy_default if case == "default" else None)
            m = measure(run["snap"], info)
            e = read_energy(run["out"])
            m["eth_history"] = (e[:, 0].tolist(), (e[:, 3] / e[0, 3]).tolist())
            run.update(m)
            runs[case][np_] = run
            chk.figure(f"{name}: after {run['steps']} steps (t = {t_end:g}): max |u/u0 - 1| = "
                       f"{m['max_du_rel']:.3e} (median u/u0 {m['median_u_ratio']:.6g}), max |v - "
                       f"v0| / c0 = {m['max_dv_c0']:.3e}, |<v> - v0| / c0 = {m['mean_dv_c0']:.2e};"
                       f" dual-energy events {run['counters'].get('dual_energy')}")
            if case == "control":
                chk.check(m["max_du_rel"] <= args.max_du, f"{name}: temperature constant, max "
                          f"|u/u0 - 1| = {m['max_du_rel']:.3e} <= {args.max_du:g}")
                chk.check(m["max_dv_c0"] <= args.max_dv, f"{name}: velocity uniform, max "
                          f"|v - v0| / c0 = {m['max_dv_c0']:.3e} <= {args.max_dv:g}")
            else:
                ok = m["max_du_rel"] <= args.max_du
                chk.figure(f"{name}: spurious heating target max |u/u0 - 1| <= {args.max_du:g}: "
                           + ("met" if ok else "MISSED (known defect, asserted by the "
                              "known-failure test)"))
        if len(runs[case]) > 1:
            compare_ranks(chk, f"{tag}.{case}", runs[case], ("max_u_ratio", "median_u_ratio"),
                          args.rank_rtol)
    if args.plot_dir:
        from gadfly_py.plot import STYLE, plt
        with plt.rc_context(STYLE):
            fig, ax = plt.subplots(figsize=(6.4, 4.2))
            for case, style in (("default", "o-"), ("control", "s-")):
                if runs[case]:
                    t, r = runs[case][min(runs[case])]["eth_history"]
                    lab = ("MfmDualEnergyEta 1e-3 (default)" if case == "default"
                           else "MfmDualEnergyEta 0")
                    ax.plot(t, np.abs(np.asarray(r) - 1.0) + 1e-16, style, ms=3, label=lab)
            ax.set_yscale("log")
            ax.set_xlabel("t")
            ax.set_ylabel(r"$|E_{th}(t)/E_{th}(0) - 1|$")
            ax.set_title(f"Cold bulk flow {args.dim}D, n = {args.n}, Mach "
                         f"{info['Mach']:.0f}: thermal energy")
            ax.legend(loc="best")
            fig.tight_layout()
            fig.savefig(plot_path(args, f"extreme_{tag}.png"))
            plt.close(fig)
    write_summary(args.summary, {"case": tag, "info": {k: (v.tolist() if hasattr(v, "tolist")
                                                           else v) for k, v in info.items()
                                                       if not isinstance(v, bytes)},
                                 "runs": {c: {str(k): v for k, v in r.items()}
                                          for c, r in runs.items()}})
    chk.finish()


if __name__ == "__main__":
    main()
