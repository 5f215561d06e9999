"""Live NFW halo + hydrostatic gas (ics/gadfly_ics/nfw_live.py, numerics.md 8.9).

The reference profiles here are rebuilt from the formulas of the module docstring (NFW with the
Kazantzidis et al. 2004 cut-off, gas f_b rho_NFW inside r_max) by plain quadrature on a fine
radial grid, not with the module's closed forms, so the module's potential, masses and f(E) are
checked against an independent computation.  One model (the defaults, with gas) and one set of
ICs are shared by all tests: building the gas pressure table is the costly part (seconds).
"""

import math

import h5py
import numpy as np
import pytest
from scipy.integrate import quad, simpson

from gadfly_ics import write_ics
from gadfly_ics import nfw_live as mod
from gadfly_ics.nfw_live import live_nfw_model, nfw_live_ics

C, RS, RD, FB, RMAX = 5.0, 0.2, 0.1, 0.15, 2.0  # the defaults: c, r_s, r_d, f_b, r_max (r_200 = 1)
NDM, NGAS = 20000, 2000
R_FAR = 1.0 + 50.0 * RD  # beyond, rho < e^-50 rho(r_200): nothing left to integrate


def _m(x):
    return np.log1p(x) - x / (1.0 + x)


AMP = 1.0 / (4.0 * math.pi * RS ** 3 * _m(C))
E_CUT = -(1.0 + 3.0 * C) / (1.0 + C) + 1.0 / RD
RHO200 = AMP / (C * (1.0 + C) ** 2)


def rho_nfw(r):
    x = r / RS
    return AMP / (x * (1.0 + x) ** 2)


def rho_dm(r):
    """Truncated NFW (module docstring / Kazantzidis et al. 2004 eq. 2)."""
    r = np.asarray(r, dtype=np.float64)
    ro = np.maximum(r, 1.0)
    return np.where(r <= 1.0, rho_nfw(r), RHO200 * ro ** E_CUT * np.exp(-(ro - 1.0) / RD))


def _cumtrapz(y, x):
    return np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(x))])


class Reference:
    """M_DM, M_tot = M_DM + M_gas, Psi and P_DM = rho sigma_r^2 on a fine grid (trapezoid rule)."""

    def __init__(self):
        r = np.unique(np.concatenate([np.geomspace(1e-6, 1.0, 20001),
                                      np.linspace(1.0, RMAX, 20001),
                                      np.linspace(RMAX, R_FAR, 20001)]))
        self.r = r
        rho = rho_dm(r)
        rho_g = np.where(r < RMAX, FB * rho_nfw(r), 0.0)
        # M_DM: the NFW formula inside r_200 (M_200 = 1), 1 + 4 pi int_1^r r'^2 rho dr' beyond
        out = r >= 1.0
        self.m_dm = _m(r / RS) / _m(C)
        self.m_dm[out] = 1.0 + _cumtrapz(4 * math.pi * r[out] ** 2 * rho[out], r[out])
        self.m_tot = self.m_dm + FB * _m(np.minimum(r, RMAX) / RS) / _m(C)
        # P = int_r^inf rho G M / r'^2 dr' and J = int_r^inf 4 pi r' rho_tot dr' (G = 1)
        p_in = _cumtrapz(rho * self.m_tot / r ** 2, r)
        j_in = _cumtrapz(4 * math.pi * r * (rho + rho_g), r)
        self.p = p_in[-1] - p_in
        self.psi = self.m_tot / r + (j_in[-1] - j_in)
        self.shell_p = _cumtrapz(4 * math.pi * r ** 2 * self.p, r)  # int 4 pi r^2 rho sigma^2

    def at(self, table, x):
        return np.interp(np.log(x), np.log(self.r), table)


@pytest.fixture(scope="module")
def ref():
    return Reference()


@pytest.fixture(scope="module")
def model():
    return live_nfw_model()  # the cached model nfw_live_ics uses for these parameters


@pytest.fixture(scope="module")
def ics():
    return nfw_live_ics(NGAS, NDM, seed=5, iterations=16, check=False)


def test_reference_potential_matches_module(ref, model):
    # sanity of the test's own grid: Psi by trapezoid vs the module's closed form; trapezoid error
    # ~ h^2 / 12 with h = 7e-4 in ln r gives < 1e-6, so 1e-5 catches a wrong term (the gas part
    # of J alone is ~ 1e-2 of Psi)
    r = np.geomspace(1e-4, 5.0, 40)
    np.testing.assert_allclose(ref.at(ref.psi, r), model.psi(r), rtol=1e-5)
    assert ref.psi[0] == pytest.approx(model.psi0, rel=1e-5)


def test_eddington_df_nonnegative_and_rebuilds_density(ref, model):
    # every node of the 3000 + 4 node grid has f > 0 except the outermost one (E = Psi(r_far),
    # f = 0 exactly: no segment below it); a node with f <= 0 would be dropped from the table
    n_nodes = mod._NODES + 4  # geometric nodes + both sides of r_200 and of r_max
    assert model.n_negative_f == 0
    assert len(model._e_tab) == n_nodes - 1
    assert np.all(np.isfinite(model._lnf_tab))
    e = np.linspace(model._e_tab[0], model._e_tab[-1], 4001)
    assert np.all(model.f(e) > 0) and np.all(model.f(np.array([-1.0, 0.0, 0.1])) == 0)
    # rho(Psi) = 4 pi int_0^Psi f(E) sqrt(2 (Psi - E)) dE = 8 sqrt(2) pi int_0^sqrt(Psi)
    # s^2 f(Psi - s^2) ds (E = Psi - s^2: no endpoint singularity), Simpson on 2e5 points, Psi
    # from the test's grid.  Tolerance 3e-3: the module measured 4e-4 (f linear in ln f between
    # nodes), and a few e-3 still separates a wrong prefactor or potential by orders of magnitude
    radii = np.array([2e-3, 2e-2, 0.2, 0.7, 1.0, 1.3, 1.8])
    rebuilt = []
    for psi in ref.at(ref.psi, radii):
        s = np.linspace(0.0, math.sqrt(psi), 200001)
        rebuilt.append(8 * math.sqrt(2) * math.pi * simpson(s ** 2 * model.f(psi - s ** 2), x=s))
    dev = np.abs(np.array(rebuilt) / rho_dm(radii) - 1.0)
    print("Eddington density deviation", dev.max())
    assert dev.max() < 3e-3


def test_velocity_dispersion_matches_jeans(ref, ics):
    f = ics.particles[1]
    r = np.linalg.norm(f["Coordinates"], axis=1)
    v2 = (f["Velocities"] ** 2).sum(axis=1) / 3.0
    edges = np.geomspace(0.03, 2.5, 9)
    # shell mean of sigma_r^2 from the isotropic Jeans equation, mass-weighted over the shell:
    # int 4 pi r^2 rho sigma^2 dr / int 4 pi r^2 rho dr = Delta(shell_p) / Delta M_DM
    want = np.diff(ref.at(ref.shell_p, edges)) / np.diff(ref.at(ref.m_dm, edges))
    worst = 0.0
    for k in range(len(edges) - 1):
        sel = (r >= edges[k]) & (r < edges[k + 1])
        n = int(sel.sum())
        assert n > 200  # enough particles for the sample variance below to mean something
        mean, err = v2[sel].mean(), v2[sel].std(ddof=1) / math.sqrt(n)
        # 3 sigma of the shell's sample mean (sampling noise, 2-4 % per shell at N_DM = 2e4)
        worst = max(worst, abs(mean - want[k]) / err)
        print(f"shell {k}: n {n} rel dev {mean / want[k] - 1:+.4f} 3 sigma {3 * err / want[k]:.4f}")
        assert abs(mean - want[k]) < 3.0 * err, (k, mean, want[k], err)
    print("Jeans sigma^2: worst shell deviation / sigma", worst)


def test_masses_positions_and_binding(ref, ics, model):
    f = ics.particles[1]
    m = f["Masses"]
    # equal masses summing to the truncated mass: round-off of a sum of 2e4 doubles (~1e-12)
    assert np.all(m == m[0]) and len(m) == NDM
    assert m.sum() == pytest.approx(ics.info["DmMass"], rel=1e-12)
    # the stated total 1.286 M_200 (docstring, 3 digits) and M_200 + 4 pi int_1^inf r^2 rho dr by
    # quad (relative accuracy ~1e-10, so 1e-8)
    tail = quad(lambda x: 4 * math.pi * x ** 2 * float(rho_dm(x)), 1.0, R_FAR + 10.0,
                epsabs=0.0, epsrel=1e-11, limit=200)[0]
    assert ics.info["DmMass"] == pytest.approx(1.286, abs=5e-4)
    assert ics.info["DmMass"] == pytest.approx(1.0 + tail, rel=1e-8)
    assert ics.info["DmMassInR200"] == 1.0
    # enclosed mass: N(<r) / N vs M_DM(<r) / M_DM within 3 binomial sigma sqrt(q (1 - q) / N)
    r = np.linalg.norm(f["Coordinates"], axis=1)
    worst = 0.0
    for x in (0.02, 0.1, 0.3, 0.6, 1.0, 1.2, 1.5):
        q_want = float(ref.at(ref.m_dm, x)) / (1.0 + tail)
        q = np.mean(r < x)
        sig = math.sqrt(q_want * (1 - q_want) / NDM)
        worst = max(worst, abs(q - q_want) / sig)
        assert abs(q - q_want) < 3.0 * sig, (x, q, q_want)
    print("M_DM(<r): worst deviation / sigma", worst)
    # gas inside r_max (remapped glass: r_u <= 1 maps to r <= r_max), at rest, total f_b M_200
    g = ics.particles[0]
    assert np.linalg.norm(g["Coordinates"], axis=1).max() <= RMAX * (1 + 1e-12)
    assert np.all(g["Velocities"] == 0)
    assert g["Masses"].sum() == pytest.approx(FB * _m(RMAX / RS) / _m(C), rel=1e-12)
    # every DM particle bound: E = v^2 / 2 - Psi(r) < 0 with the test's Psi.  Tighter: f = 0
    # for binding energies below Psi(r_far) (the DF table starts there), so E < -Psi(r_far);
    # 10 % slack for the centre-of-mass shifts (~1e-3 in r and v; max E over 100 seeds -0.37)
    energy = 0.5 * (f["Velocities"] ** 2).sum(axis=1) - ref.at(ref.psi, r)
    print("max DM energy", energy.max(), "bound", -0.9 * float(ref.at(ref.psi, R_FAR)))
    assert energy.max() < -0.9 * float(ref.at(ref.psi, R_FAR)) < 0
    assert ics.info["SpeedBoundExceeded"] == 0  # the rejection bound was never exceeded


def test_written_file(ics, tmp_path):
    (path,) = write_ics(ics, str(tmp_path / "nfw_live"))
    n_gas = len(ics.particles[0]["Masses"])
    assert n_gas == ics.info["NPart"] and abs(n_gas - NGAS) < 0.05 * NGAS  # "about" npart_gas
    want = np.array([n_gas, NDM, 0, 0, 0, 0])
    with h5py.File(path, "r") as h:
        a = h["Header"].attrs
        assert np.array_equal(np.asarray(a["NumPart_ThisFile"], dtype=np.int64), want)
        assert np.array_equal(np.asarray(a["NumPart_Total"], dtype=np.int64), want)
        assert np.all(a["NumPart_Total_HighWord"] == 0)
        # per-particle Masses are always stored, MassTable stays zero (ictypes conventions)
        assert a["MassTable"].shape == (6,) and np.all(a["MassTable"] == 0)
        assert a["BoxSize"] == 0.0  # isolated
        assert sorted(k for k in h if k.startswith("PartType")) == ["PartType0", "PartType1"]
        g0, g1 = h["PartType0"], h["PartType1"]
        assert g0["Coordinates"].shape == (n_gas, 3) and g1["Coordinates"].shape == (NDM, 3)
        assert "InternalEnergy" in g0 and "InternalEnergy" not in g1
        np.testing.assert_array_equal(g1["Masses"][...], ics.particles[1]["Masses"])
        np.testing.assert_array_equal(g1["Velocities"][...], ics.particles[1]["Velocities"])
        np.testing.assert_array_equal(g0["InternalEnergy"][...], ics.particles[0]["InternalEnergy"])
        ids = np.concatenate([g0["ParticleIDs"][...], g1["ParticleIDs"][...]])
        assert np.array_equal(np.sort(ids), np.arange(1, n_gas + NDM + 1, dtype=np.uint64))
        info = h["ICInfo"].attrs
        assert info["NfwConcentration"] == 5.0 and info["NPartDm"] == NDM
        assert info["DmMass"] == pytest.approx(ics.info["DmMass"], rel=1e-15)
        assert info["Generator"] in (b"nfw-live", "nfw-live")
