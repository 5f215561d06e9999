"""The validation checkers (scripts/check_sod.py, check_sedov.py, check_kh.py) on synthetic
GADGET-profile snapshots: particles placed on the analytic solutions must pass, perturbed
ones (shifted, wrong time, anisotropic, wrong growth) must fail with the failing check named.
"""

import math
import os
import sys

import h5py
import numpy as np
import pytest

_SCRIPTS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if _SCRIPTS not in sys.path:
    sys.path.insert(0, _SCRIPTS)

import check_kh  # noqa: E402
import check_sedov  # noqa: E402
import check_sod  # noqa: E402
from gadfly_py.checktools import CheckResult, parse_assert  # noqa: E402
from gadfly_py.riemann import periodic_tube_solution  # noqa: E402
from gadfly_py.sedov import sedov_solution, surface_factor  # noqa: E402

ics_mod = pytest.importorskip("gadfly_ics")
from gadfly_ics.ictypes import ICs, gas_fields, make_box  # noqa: E402
from gadfly_ics.kh import kh_ics  # noqa: E402
from gadfly_ics.sedov import sedov_ics  # noqa: E402
from gadfly_ics.sod import sod_ics  # noqa: E402
from gadfly_ics.writer import write_ics  # noqa: E402


# --- synthetic snapshots ----------------------------------------------------------------------
def _sod_positions(t, left, right, gamma, n, shift):
    """x of n equal-mass particles following the exact tube density (shifted by ``shift``)."""
    xf = (np.arange(400000) + 0.5) * (2.0 / 400000)
    rf = periodic_tube_solution(xf - shift, t, left, right, gamma)[0]
    cm = np.concatenate([[0.0], np.cumsum(rf) * (xf[1] - xf[0])])
    edges = np.concatenate([[0.0], xf + 0.5 * (xf[1] - xf[0])])
    x = np.interp((np.arange(n) + 0.5) * cm[-1] / n, cm, edges)
    return np.mod(x, 2.0), cm[-1] / n


def make_sod(base, t=0.15, dim=1, shift=0.0, gamma=5 / 3, n=3600, ntrans=3, p_r=None):
    """Sod snapshot at time t (GADGET profile, /ICInfo from gadfly_ics.sod, Density)."""
    info = sod_ics(dim=1, npart=9 * 40, gamma=gamma, p_r=p_r).info
    left = (info["RhoLeft"], 0.0, info["PressureLeft"])
    right = (info["RhoRight"], 0.0, info["PressureRight"])
    x, m = _sod_positions(t, left, right, gamma, n, shift)
    rho, u, p = periodic_tube_solution(x - shift, t, left, right, gamma)
    if dim == 3:
        w = 0.1
        a = (np.arange(ntrans) + 0.5) * w / ntrans
        yy, zz = np.meshgrid(a, a, indexing="ij")
        k = ntrans * ntrans
        pos = np.stack([np.repeat(x, k), np.tile(yy.ravel(), n), np.tile(zz.ravel(), n)], axis=1)
        rho, u, p = (np.repeat(q, k) for q in (rho, u, p))
        m = m * w * w / k
        box = make_box([2.0, w, w], 3)
    else:
        pos = x[:, None]
        box = make_box([2.0], 1)
    vel = np.zeros((len(pos), 3))
    vel[:, 0] = u
    gas = gas_fields(pos, m, p / ((gamma - 1) * rho), vel=vel)
    gas["Density"] = rho
    info = dict(info, Dimension=dim, BoxSides=box)
    return write_ics(ICs(dim=dim, box=box, particles={0: gas}, info=info, time=t), base)[0]


def make_sedov(base, dim=3, n=32, t=0.05, t_true=None, stretch=1.0):
    """Lattice remapped radially so that equal-mass particles follow the Sedov density at
    ``t_true`` (default t); ``stretch`` elongates the blast along x (asymmetry)."""
    ics = sedov_ics(dim=dim, n=n)
    info = ics.info
    g, E, r0, c = info["Gamma"], info["Energy"], info["Rho0"], info["Centre"][:dim]
    tt = t if t_true is None else t_true
    sol = sedov_solution(g, dim)
    R = float(sol.shock_radius(tt, E, r0))
    rf = np.linspace(0.0, R, 20001)
    f = surface_factor(dim) * rf ** (dim - 1) * sol.profile(rf, tt, E, r0)[0]
    M = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(rf))])
    gas = ics.particles[0]
    d = gas["Coordinates"][:, :dim] - c
    r = np.sqrt(np.sum(d * d, axis=1))
    rn = r.copy()
    inside = r < R
    rn[inside] = np.interp(r0 * surface_factor(dim) * r[inside] ** dim / dim, M, rf)
    dn = d * (rn / np.where(r > 0, r, 1.0))[:, None]
    dn[:, 0] *= stretch
    rho, v, P = sol.profile(rn, tt, E, r0, p0=info["P0"])
    gas["Coordinates"][:, :dim] = np.mod(c + dn, 1.0)
    gas["Velocities"][:, :dim] = dn / np.where(rn > 0, rn, 1.0)[:, None] * v[:, None]
    gas["InternalEnergy"] = P / ((g - 1) * rho)
    gas["Density"] = rho
    ics.time = t
    return write_ics(ics, base)[0]


def make_kh_series(outdir, sigma=1.0 / 0.7, times=np.linspace(0.0, 1.5, 7), n=32):
    """snap_NNN files with v_y = 0.01 e^(sigma t) sin(4 pi x) on KH ICs."""
    os.makedirs(outdir, exist_ok=True)
    for i, t in enumerate(times):
        ics = kh_ics(n=n, method="rows")
        gas = ics.particles[0]
        gas["Velocities"][:, 1] = 0.01 * math.exp(sigma * t) * np.sin(
            4 * math.pi * gas["Coordinates"][:, 0])
        gas["Density"] = gas["_density"]
        ics.time = float(t)
        write_ics(ics, os.path.join(outdir, f"snap_{i:03d}"))
    return outdir


# --- Sod ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def sod_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("sod")
    return {"ok": make_sod(str(d / "ok")), "shift": make_sod(str(d / "shift"), shift=0.03),
            "ok3d": make_sod(str(d / "ok3d"), dim=3, n=1800),
            "shift3d": make_sod(str(d / "shift3d"), dim=3, n=1800, shift=-0.02), "dir": d}


def test_sod_exact_passes(sod_files):
    for key in ("ok", "ok3d"):
        res = check_sod.check(sod_files[key], max_l1_density=0.01, max_l1_velocity=0.01,
                              max_l1_pressure=0.01, max_plateau_error=1e-6,
                              max_shock_offset=0.005)
        m = res.measured
        assert res.passed, res.failures
        assert m["l1p_density"] < 1e-12 and m["l1p_velocity"] < 1e-12
        assert m["nbins"] == 45 and (m["x_lo"], m["x_hi"]) == (0.70, 1.40)
        assert abs(m["contact_offset"]) < 0.005
        assert m["plateau_u_dev"] < 1e-9 and m["plateau_p_dev"] < 1e-9
    # The bin-averaged exact solution removes most of the binning error.
    avg = check_sod.check(sod_files["ok"], mode="average").measured
    assert avg["l1_density"] < 0.5 * check_sod.check(sod_files["ok"]).measured["l1_density"]


def test_sod_shifted_fails(sod_files, capsys):
    for key in ("shift", "shift3d"):
        res = check_sod.check(sod_files[key], max_l1_density=0.01, max_shock_offset=0.01)
        assert not res.passed
        assert any(f.startswith("l1_density <= 0.01") for f in res.failures)
        assert any(f.startswith("abs_shock_offset") for f in res.failures)
        assert res.measured["l1_density"] > 0.02
    rc = check_sod.main([sod_files["shift"], "--max-l1-density", "0.01"])
    out = capsys.readouterr().out
    assert rc == 1 and "FAIL  l1_density <= 0.01" in out
    assert check_sod.main([sod_files["ok"], "--assert", "l1_pressure<=0.01",
                           "--assert", "p_star_error<1e-9"]) == 0
    assert check_sod.main([sod_files["ok"], "--assert", "no_such_key<=1"]) == 1


def test_sod_states_from_initcondfile_and_options(sod_files, tmp_path):
    """A code snapshot has no /ICInfo: it is found through /Parameters/InitCondFile; the
    states can also be given on the command line (wrong ones must fail)."""
    src = make_sod(str(tmp_path / "src"), gamma=1.4, p_r=0.2)
    ics_path = str(tmp_path / "sod_ics.hdf5")
    snap = str(tmp_path / "snap_003.hdf5")
    for path in (ics_path, snap):
        with h5py.File(src, "r") as a, h5py.File(path, "w") as b:
            for k in a:
                if path == snap and k == "ICInfo":
                    continue
                a.copy(k, b)
    with h5py.File(snap, "a") as f:
        p = f.require_group("Parameters")
        p.attrs["InitCondFile"] = np.bytes_("sod_ics")
        p.attrs["GammaAdiabatic"] = 1.4
    res = check_sod.check(snap, max_l1_density=0.01, max_l1_pressure=0.01)
    assert res.passed, res.failures
    assert res.measured["states_from"] == "ICInfo" and res.measured["P_R"] == 0.2
    # Without the IC file the default states (P_R = 0.1) are used, and the check fails.
    os.remove(ics_path)
    lost = check_sod.check(snap, max_l1_pressure=0.01)
    assert lost.measured["states_from"] == "defaults/options" and not lost.passed
    with h5py.File(src, "r") as a, h5py.File(ics_path, "w") as b:
        for k in a:
            a.copy(k, b)
    # Explicit (wrong) right pressure: the exact solution changes, the check fails.
    bad = check_sod.check(snap, max_l1_pressure=0.01, right=(0.125, 0.0, 0.1))
    assert not bad.passed
    # Explicit correct states reproduce the ICInfo result.
    same = check_sod.check(snap, left=(1, 0, 1), right=(0.125, 0, 0.2), gamma=1.4)
    assert same.measured["l1_density"] == pytest.approx(res.measured["l1_density"])


# --- Sedov -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def sedov_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("sedov")
    return {"ok": make_sedov(str(d / "ok")), "late": make_sedov(str(d / "late"), t_true=0.065),
            "ellipse": make_sedov(str(d / "ell"), stretch=1.08),
            "ok2d": make_sedov(str(d / "ok2d"), dim=2, n=96)}


LIMITS = dict(max_radius_error=0.02, max_l1_density=0.05, max_angular_scatter=0.01,
              max_sector_scatter=0.08, min_peak_density=3.0)


def test_sedov_exact_passes(sedov_files):
    for key in ("ok", "ok2d"):
        res = check_sedov.check(sedov_files[key], **LIMITS)
        m = res.measured
        assert res.passed, res.failures
        assert m["R_exact"] == pytest.approx(0.3475 if key == "ok" else 0.25799, abs=1e-4)
        assert m["edge_error"] < 0.01 and m["l1p_density"] < 1e-10
        assert m["shock_scatter"] < 1e-3


def test_sedov_wrong_time_and_asymmetry_fail(sedov_files, capsys):
    late = check_sedov.check(sedov_files["late"], **LIMITS)
    assert any(f.startswith("radius_error <= 0.02") for f in late.failures)
    assert late.measured["radius_error"] > 0.05
    ell = check_sedov.check(sedov_files["ellipse"], **LIMITS)
    assert any(f.startswith("shock_scatter <= 0.01") for f in ell.failures)
    assert any(f.startswith("sector_scatter") for f in ell.failures)
    assert check_sedov.main([sedov_files["late"], "--max-radius-error", "0.02"]) == 1
    assert "FAIL  radius_error <= 0.02" in capsys.readouterr().out
    # Overriding the energy moves the analytic radius: R ~ E^(1/5).
    big = check_sedov.check(sedov_files["ok"], energy=2.0).measured
    assert big["R_exact"] == pytest.approx(0.3475 * 2 ** 0.2, abs=1e-4)


# --- KH ----------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def kh_dir(tmp_path_factory):
    return make_kh_series(str(tmp_path_factory.mktemp("kh") / "out"))


def test_kh_growth_checks(kh_dir, tmp_path, capsys):
    res = check_kh.check(kh_dir, fit_window=(0.0, 1.0), reference_time=0.7, max_rate_error=0.02)
    assert res.passed, res.failures
    m = res.measured
    assert m["nsnap"] == 7 and m["M_first"] == pytest.approx(0.01, rel=0.02)
    assert m["sigma"] == pytest.approx(1 / 0.7, rel=1e-3)
    slow = check_kh.check(kh_dir, reference_time=0.35, max_rate_error=0.2)
    assert not slow.passed and slow.failures[0].startswith("rate_error <= 0.2")
    # Reference table: this run written as reference passes; a 20% higher one fails.
    ref = str(tmp_path / "ref.txt")
    check_kh.check(kh_dir, write_reference=ref)
    assert check_kh.check(kh_dir, reference_table=ref, max_reference_error=1e-9).passed
    t_ref, M_ref = np.loadtxt(ref, unpack=True)
    hi = check_kh.check(kh_dir, reference_table=(t_ref, 1.2 * M_ref), max_reference_error=0.1)
    assert not hi.passed and hi.measured["ref_max_rel"] == pytest.approx(1 - 1 / 1.2, rel=1e-6)
    assert check_kh.main([kh_dir, "--reference-time", "0.35", "--max-rate-error", "0.2"]) == 1
    out = capsys.readouterr().out
    assert "FAIL  rate_error" in out and "0.01" in out  # the t, M table is printed


# --- plots and plumbing ------------------------------------------------------------------------
def test_plots_written(sod_files, sedov_files, kh_dir, tmp_path):
    for mod, src, args in ((check_sod, sod_files["ok3d"], []),
                           (check_sedov, sedov_files["ok2d"], []),
                           (check_kh, kh_dir, ["--reference-time", "0.7"])):
        out = str(tmp_path / f"{mod.__name__}.png")
        assert mod.main([src, "--plot", out] + args) == 0
        assert os.path.getsize(out) > 10000
        with open(out, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_assert_parsing():
    assert parse_assert("l1_density<=0.03") == ("l1_density", "<=", 0.03)
    assert parse_assert(" peak_density >= 2.5 ") == ("peak_density", ">=", 2.5)
    with pytest.raises(ValueError):
        parse_assert("l1_density=<0.03")
    r = CheckResult(measured={"a": 1.0, "b": math.nan})
    r.apply_asserts(["a<2", "a>1", "b<=1"])
    assert len(r.failures) == 2 and r.failures[0].startswith("a > 1")
    assert "FAILED (2 check(s))" in r.report("t")


def test_sod_single_interface_option(sod_files):
    """--x0: a classic one-interface tube; near x = 1 it equals the periodic tube solution."""
    res = check_sod.check(sod_files["ok"], x0=1.0, x_range=(0.7, 1.4), max_l1_density=0.01,
                          max_plateau_error=1e-6)
    assert res.passed, res.failures
    # Default window of the single-interface geometry: the disturbed region, padded.
    m = check_sod.check(sod_files["ok"], x0=1.0).measured
    assert m["x_lo"] < 0.8 and 1.25 < m["x_hi"] < 1.5
    wrong = check_sod.check(sod_files["ok"], x0=1.05, x_range=(0.7, 1.4), max_l1_density=0.01)
    assert not wrong.passed
