"""scripts/plot_box.py and scripts/bench_active_fraction.py on constructed inputs."""

import h5py
import numpy as np

import bench_active_fraction
import plot_box


def test_temperature_inverts_u():
    # u = k T / ((gamma - 1) mu m_p): 100 K neutral, 1e6 K ionised (mu of X = 0.76).
    gamma, v = 5.0 / 3.0, 1e5
    for t, mu in ((100.0, plot_box.MU_NEUTRAL), (1e6, plot_box.MU_IONISED)):
        u = plot_box.K_B * t / ((gamma - 1) * mu * plot_box.M_P) / v ** 2
        assert abs(plot_box.temperature(np.array([u]), v, gamma)[0] / t - 1) < 1e-12
    assert abs(plot_box.MU_NEUTRAL - 1.2195) < 1e-4 and abs(plot_box.MU_IONISED - 0.5882) < 1e-4


def test_projection_conserves_mass_and_wraps():
    pos = np.array([[0.5, 0.5, 0.1], [1.5, 0.5, 0.9], [-0.5, 9.5, 0.3]])  # two outside [0, 10)
    grid = plot_box.projection(pos, np.array([1.0, 2.0, 3.0]), 10.0, 2, 10)
    assert abs(grid.mean() - 1) < 1e-12
    assert grid[0, 0] * grid.mean() == grid[0, 0] and grid[9, 9] > 0  # -0.5 -> 9.5


def test_plot_box_writes_a_figure(tmp_path, monkeypatch):
    rng = np.random.default_rng(1)
    path = tmp_path / "snap.hdf5"
    with h5py.File(path, "w") as f:
        f.create_group("Header").attrs.update({"BoxSize": 10.0, "Redshift": 1.0})
        for t in (0, 1):
            g = f.create_group(f"PartType{t}")
            g["Coordinates"] = rng.uniform(0, 10, (200, 3))
            g["Masses"] = np.ones(200)
        f["PartType0/Density"] = rng.uniform(0.1, 10, 200) * 0.2
        f["PartType0/InternalEnergy"] = rng.uniform(1, 100, 200)
    out = tmp_path / "box.png"
    monkeypatch.setattr("sys.argv", ["plot_box.py", str(path), "-o", str(out), "--cells", "16"])
    assert plot_box.main() == 0 and out.stat().st_size > 0


def write_run(out, active, n, base_ms, per_active_ms):
    """cpu.txt and info.txt of a run whose step time is base + per_active * active."""
    out.mkdir()
    with open(out / "cpu.txt", "w") as cpu, open(out / "info.txt", "w") as info:
        cpu.write("# Step, Time, CPUs, then per phase: name seconds-this-step seconds-total percent\n")
        for s, k in enumerate(active):
            t = 0.1 + 0.001 * s
            gravity = 1e-3 * (base_ms + per_active_ms * k)
            cpu.write(f"Step {s}, Time: {t}, CPUs: 1\n  gravity {gravity:.9f} 0 0%\n"
                      f"  drift 0.000000 0 0%\n  io 0.000000 0 0%\n")
            info.write(f"Sync-Point {s}, Time: {t}, Redshift: 0, Systemstep: 1e-3, "
                       f"Nsync-all: {k}, Nsync-hyd: 0\n")


def test_fit_recovers_the_constant_and_the_slope(tmp_path, capsys):
    n = 1000
    active = [n] + [1, 3, 10, 30, 100, 300, 1000] * 3
    write_run(tmp_path / "out", active, n, base_ms=0.5, per_active_ms=0.02)
    run = bench_active_fraction.read_run(tmp_path / "out")
    assert run["n"] == n and len(run["steps"]) == len(active) - 1  # step 0 is left out
    rows, (t0, t1, full), _, _ = bench_active_fraction.analyse(run, include_output=False)
    assert abs(t0 - 0.5e-3) < 1e-9 and abs(t1 - 0.02e-3) < 1e-12
    assert abs(full - 20.5e-3) < 1e-9
    # f = 1e-3 ... 0.1 one group each; 0.3 and 1 share the last, [0.3, 1]
    assert [r[2] for r in rows] == [3, 3, 3, 3, 3, 6]
