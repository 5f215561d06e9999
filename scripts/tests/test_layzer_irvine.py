"""The Layzer-Irvine budget (gadfly_py.layzer_irvine, scripts/layzer_irvine.py) on energies
constructed to satisfy the cosmic energy equation exactly, with and without a logged source."""

import numpy as np

from gadfly_py.layzer_irvine import budget, read_energy, read_sources

import layzer_irvine

GAMMA = 5.0 / 3.0
HEADER = "# time E_total E_kinetic E_thermal p_x p_y p_z mass E_potential\n"


def write_energy(path, a, K, U, W):
    with open(path, "w") as f:
        f.write(HEADER)
        for t, e, k, u, w in zip(a, K + U + W, K, U, W):
            f.write(f"{t:.17e} {e:.17e} {k:.17e} {u:.17e} 0 0 0 1 {w:.17e}\n")


def exact_history(a, dS_at=None, dS=0.0):
    """K = a^(1/2), U = 0.1 a^(-1/2) and W such that d(aE)/da = -(K + (3 gamma - 4) U) + a dS,
    the constant 7 in aE a lattice energy 7 / a (which the equation carries exactly)."""
    K = np.sqrt(a)
    U = 0.1 / np.sqrt(a)
    # int (K + U) da = (2/3) a^(3/2) + 0.2 a^(1/2) (3 gamma - 4 = 1)
    aE = 7.0 - (2.0 / 3.0) * a ** 1.5 - 0.2 * np.sqrt(a)
    if dS_at is not None:
        aE = aE + np.where(a >= dS_at, dS_at * dS, 0.0)
    W = aE / a - K - U
    return K, U, W


def test_exact_history_has_no_residual(tmp_path):
    a = np.geomspace(0.02, 1.0, 200)
    K, U, W = exact_history(a)
    write_energy(tmp_path / "energy.txt", a, K, U, W)
    b = budget(read_energy(str(tmp_path / "energy.txt")), GAMMA, np.zeros((0, 2)))
    # The trapezoid rule on 200 points in ln a: error ~ (d ln a)^2 / 12 ~ 3e-5 of int K da.
    assert np.max(np.abs(b["R"][1:] / b["intK"][1:])) < 1e-4
    # W_s = W - a0 W0 / a vanishes at the start.
    assert b["aW"][0] == 0.0


def test_logged_source_is_booked(tmp_path):
    a = np.geomspace(0.02, 1.0, 200)
    a_src = a[120]
    K, U, W = exact_history(a, dS_at=a_src, dS=0.3)
    write_energy(tmp_path / "energy.txt", a, K, U, W)
    log = tmp_path / "gadfly.log"
    log.write_text(f"Step     41  a={a_src:.17g}  z=1 dlna=1e-3 active=10\n"
                   f"ENTROPY SWITCH step 41: 3 particle step(s) took the adiabatic u, energy "
                   f"changed by 0.25 (run: 3, 0.25)\n"
                   f"SYNC FLOOR: 2 particle(s) held at half their u of the step's start, energy "
                   f"added 0.05\n"
                   f"Step     42  a={a_src:.17g}  z=1 dlna=0 active=10\n")
    sources = read_sources(str(log))
    assert sources.shape == (2, 2) and abs(sources[:, 1].sum() - 0.3) < 1e-15
    e = read_energy(str(tmp_path / "energy.txt"))
    with_src = budget(e, GAMMA, sources)
    without = budget(e, GAMMA, np.zeros((0, 2)))
    assert np.max(np.abs(with_src["R"][1:] / with_src["intK"][1:])) < 1e-4
    # Unbooked, the residual after the source is the source itself, a dS.
    assert abs(without["R"][-1] - a_src * 0.3) < 1e-4 * without["intK"][-1]


def test_cli_prints_the_summary(tmp_path, capsys, monkeypatch):
    a = np.geomspace(0.02, 1.0, 50)
    write_energy(tmp_path / "energy.txt", a, *exact_history(a))
    monkeypatch.setattr("sys.argv", ["layzer_irvine.py", str(tmp_path / "energy.txt"),
                                     "--plot", str(tmp_path / "li.png")])
    assert layzer_irvine.main() == 0
    assert "Layzer-Irvine at a = 1" in capsys.readouterr().out
    assert (tmp_path / "li.png").stat().st_size > 0
