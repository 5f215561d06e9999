#!/usr/bin/env python3
"""Noh implosion (numerics.md 8.5), MFM 2D (cylindrical) or 3D (spherical).

ICs: ``make_ics.py noh --dim D --n N`` (periodic box [0, 2)^D, cubic lattice, rho = 1,
P = 1e-6, v = -r_hat, gamma 5/3). The exact solution: shock at r_s = t/3, inside rho =
4^D (16 in 2D, 64 in 3D), u = 1/2, v = 0; outside rho = (1 + t/r)^(D-1), v = -1. The
periodic box makes the flow diverge at its faces, so only r + t < 1 is compared.

Asserts, besides the common checks of extreme_common (finishes; no negative pressure:
rho, P, u > 0 in every snapshot; energy bounded by the measured value where the dual-energy
switch fired -- it does in the cold, kinetic-dominated inflow):

* median post-shock density in 0.3 < r/r_s < 0.8 within ``--max-post-density-error`` of
  4^D (numerics.md 8.5 target 10 %);
* shock radius (the binned density crosses the mean of the post-shock value and the
  exact pre-shock value at r_s) within ``--max-shock-error`` post-shock spacings of t/3;
* pre-shock density in 1.2 r_s < r < 1 - t within ``--max-pre-density-error`` (median);
* symmetry: rms over 8 angular sectors of the sector-median post-shock density, relative,
  below ``--max-sector-scatter`` (no carbuncle / axis-aligned artefacts);
* figures agree between rank counts to ``--rank-rtol``.
Reported: the density at r < 0.3 r_s (wall heating lowers it, allowed by numerics.md).
"""

from __future__ import annotations

import numpy as np

from extreme_common import (Checker, base_params, compare_ranks, executable, extreme_parser,
                            ic_path, plot_path, run_and_check, setup_paths, write_summary)


def measure(snap: str, dim: int, half_width: float = 1.0, gamma: float = 5.0 / 3.0):
    from gadfly_ics.extreme import noh_exact_density
    from gadfly_py.snapshot import read_snapshot
    s = read_snapshot(snap)
    g = s.gas
    x = np.asarray(g["Coordinates"])[:, :dim] - half_width
    r = np.sqrt(np.sum(x * x, axis=1))
    rho, P = np.asarray(g["Density"]), np.asarray(g["Pressure"])
    v = np.asarray(g["Velocities"])[:, :dim]
    vr = np.sum(v * x, axis=1) / r
    t = s.time
    rs = 0.5 * (gamma - 1.0) * t
    rho_post = ((gamma + 1) / (gamma - 1)) ** dim
    post = (r > 0.3 * rs) & (r < 0.8 * rs)
    pre = (r > 1.2 * rs) & (r < half_width - t)
    m = {"time": t, "r_s_exact": rs, "rho_post_exact": rho_post,
         "rho_post": float(np.median(rho[post])), "n_post": int(np.count_nonzero(post)),
         "rho_centre": float(np.median(rho[r < 0.3 * rs])),
         "vr_post": float(np.median(vr[post])), "P_post": float(np.median(P[post])),
         "pre_density_error": float(np.median(rho[pre] / noh_exact_density(r[pre], t, dim,
                                                                            gamma) - 1.0))}
    m["post_density_error"] = abs(m["rho_post"] / rho_post - 1.0)
    # shock radius from the binned profile
    edges = np.linspace(0.5 * rs, 1.5 * rs, 41)
    idx = np.digitize(r, edges) - 1
    c, mb = [], []
    for k in range(len(edges) - 1):
        sel = idx == k
        if np.any(sel):
            c.append(0.5 * (edges[k] + edges[k + 1]))
            mb.append(np.median(rho[sel]))
    c, mb = np.array(c), np.array(mb)
    level = 0.5 * (rho_post + (1.0 + t / rs) ** (dim - 1))
    above = np.nonzero(mb >= level)[0]
    k = above[-1] if len(above) else 0
    r_sh = float(c[k] + (level - mb[k]) * (c[k + 1] - c[k]) / (mb[k + 1] - mb[k])) \
        if k + 1 < len(c) else float("nan")
    m["r_shock"] = r_sh
    m["shock_error"] = r_sh - rs
    # angular sectors of the post-shock region
    if dim == 2:
        sector = ((np.arctan2(x[:, 1], x[:, 0]) + np.pi) / (2 * np.pi) * 8).astype(int) % 8
    else:
        sector = (((np.arctan2(x[:, 1], x[:, 0]) + np.pi) / (2 * np.pi) * 4).astype(int) % 4
                  + 4 * (x[:, 2] > 0))
    med = np.array([np.median(rho[post & (sector == k)]) for k in range(8)
                    if np.any(post & (sector == k))])
    m["sector_scatter"] = float(np.std(med) / np.mean(med))
    return m, (r, rho, P, vr, t, rs, dim)


def plot(data, path, gamma=5.0 / 3.0):
    from gadfly_ics.extreme import noh_exact_density
    from gadfly_py.plot import STYLE, plt
    r, rho, P, vr, t, rs, dim = data
    rf = np.linspace(1e-3, 1.0, 2000)
    er = noh_exact_density(rf, t, dim, gamma)
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 3, figsize=(13, 4))
        sel = r < 1.0
        axes[0].plot(r[sel], rho[sel], ".", ms=1.2, color="C0", alpha=0.5, rasterized=True,
                     label="MFM particles")
        axes[0].plot(rf, er, "-", color="k", lw=1, label="exact")
        axes[0].axvline(1.0 - t, color="0.6", ls=":", lw=1)
        axes[0].set_ylabel(r"$\rho$")
        axes[0].legend(loc="upper right")
        axes[1].plot(r[sel], P[sel], ".", ms=1.2, color="C0", alpha=0.5, rasterized=True)
        pe = np.where(rf < rs, (gamma - 1) * er * 0.5, 0.0)
        axes[1].plot(rf, pe, "-", color="k", lw=1)
        axes[1].set_ylabel("$P$")
        axes[2].plot(r[sel], vr[sel], ".", ms=1.2, color="C0", alpha=0.5, rasterized=True)
        axes[2].plot(rf, np.where(rf < rs, 0.0, -1.0), "-", color="k", lw=1)
        axes[2].set_ylabel(r"$v_r$")
        for ax in axes:
            ax.set_xlabel("r")
            ax.set_xlim(0, 1.0)
        fig.suptitle(f"Noh {dim}D, t = {t:.3g}: exact valid for r < 1 - t (dotted)")
        fig.tight_layout()
        fig.savefig(path)
        plt.close(fig)


def main() -> None:
    ap = extreme_parser(__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, choices=(2, 3), default=2)
    ap.add_argument("--n", type=int, default=80)
    ap.add_argument("--t-end", type=float, default=0.6)
    ap.add_argument("--max-step", type=float, default=0.01,
                    help="MaxSizeTimestep (the cold inflow would otherwise take t_end)")
    ap.add_argument("--max-post-density-error", type=float, default=0.10)
    ap.add_argument("--max-pre-density-error", type=float, default=0.05)
    ap.add_argument("--max-shock-error", type=float, default=2.0,
                    help="|r_shock - t/3| in post-shock spacings")
    ap.add_argument("--max-sector-scatter", type=float, default=0.02)
    ap.add_argument("--rank-rtol", type=float, default=1e-4)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    exe = executable(args, args.dim)
    tag = f"noh{args.dim}d_n{args.n}"
    chk = Checker(tag)
    ic = ic_path(args.source_dir, args.workdir, "ics", "noh", "--dim", str(args.dim), "--n",
                 str(args.n))
    p = base_params(ic, args.t_end, n_snap=2, MaxSizeTimestep=args.max_step)
    dx_post = 2.0 / args.n / 4.0  # lattice spacing / 4: 4^D compression in D dimensions
    by_rank = {}
    for np_ in args.ranks:
        run = run_and_check(args, chk, exe, np_, args.workdir, f"np{np_}", p, ic, v_typ=1.0)
        m, data = measure(run["snap"], args.dim)
        if np_ == args.ranks[0] and args.plot_dir:
            plot(data, plot_path(args, f"extreme_{tag}.png"))
        run.update(m)
        by_rank[np_] = run
        tg = f"np{np_}"
        chk.figure(f"{tg}: post-shock rho {m['rho_post']:.4g} (exact {m['rho_post_exact']:g}, "
                   f"{m['n_post']} particles), centre rho {m['rho_centre']:.4g}, v_r "
                   f"{m['vr_post']:.2e}, P {m['P_post']:.4g}; shock at {m['r_shock']:.4f} "
                   f"(exact {m['r_s_exact']:.4f}); pre-shock rho error "
                   f"{m['pre_density_error']:+.3e};"
                   f" sector scatter {m['sector_scatter']:.2e}")
        chk.check(m["post_density_error"] <= args.max_post_density_error,
                  f"{tg}: |rho_post / {m['rho_post_exact']:g} - 1| = {m['post_density_error']:.4f}"
                  f" <= {args.max_post_density_error:g}")
        lim = args.max_shock_error * dx_post
        chk.check(abs(m["shock_error"]) <= lim,
                  f"{tg}: |r_shock - t/3| = {abs(m['shock_error']):.2e} <= {lim:.3g} "
                  f"({args.max_shock_error:g} post-shock spacings)")
        chk.check(abs(m["pre_density_error"]) <= args.max_pre_density_error,
                  f"{tg}: pre-shock density error {m['pre_density_error']:+.3e} within "
                  f"{args.max_pre_density_error:g}")
        chk.check(m["sector_scatter"] <= args.max_sector_scatter,
                  f"{tg}: angular scatter of the post-shock density {m['sector_scatter']:.2e} "
                  f"<= {args.max_sector_scatter:g}")
    compare_ranks(chk, tag, by_rank, ("rho_post", "r_shock", "pre_density_error", "min_P"),
                  args.rank_rtol)
    write_summary(args.summary, {"case": tag, "runs": by_rank})
    chk.finish()


if __name__ == "__main__":
    main()
