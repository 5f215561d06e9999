"""scripts/bench_cosmo.py's readers on constructed inputs (the runs themselves are a benchmark)."""

import h5py
import numpy as np

import bench_cosmo

CPU_BLOCK = """Step {s}, Time: 0.5, CPUs: 2, HighestActiveTimeBin: 20
                          diff                 cumulative
total                     1.00  100.0%     {total:.2f}  100.0%
  treegrav                0.80   80.0%      {tree:.2f}   60.0%
  pm_grav                 0.01    1.0%       {pm:.2f}    0.5%
"""


def test_g4_cumulative_reads_the_last_block(tmp_path):
    path = tmp_path / "cpu.txt"
    path.write_text(CPU_BLOCK.format(s=1, total=10, tree=6, pm=0.5)
                    + CPU_BLOCK.format(s=2, total=20, tree=12.25, pm=0.75))
    assert bench_cosmo.g4_cumulative(path, "treegrav") == 12.25
    assert bench_cosmo.g4_cumulative(path, "pm_grav") == 0.75
    assert bench_cosmo.g4_cumulative(path, "missing") == 0.0


def write_snapshot(path, pos, box):
    with h5py.File(path, "w") as f:
        f.create_group("Header").attrs.update(
            {"BoxSize": box, "Time": 1.0, "Redshift": 0.0, "MassTable": [0.0] * 6,
             "NumPart_ThisFile": [0, len(pos), 0, 0, 0, 0],
             "NumPart_Total": [0, len(pos), 0, 0, 0, 0], "NumFilesPerSnapshot": 1})
        g = f.create_group("PartType1")
        g["Coordinates"] = pos
        g["Masses"] = np.ones(len(pos))
        g["ParticleIDs"] = np.arange(len(pos), dtype=np.uint64)


def test_pk_deviation_against_itself_and_a_clustered_copy(tmp_path):
    rng = np.random.default_rng(3)
    box, n = 10000.0, 8
    pos = rng.uniform(0, box, (4000, 3))
    write_snapshot(tmp_path / "a.hdf5", pos, box)
    # Half the particles pulled halfway towards one point: far more power at every k.
    clustered = pos.copy()
    clustered[:2000] = 0.5 * (clustered[:2000] + 0.5 * box)
    write_snapshot(tmp_path / "b.hdf5", clustered, box)
    ref = bench_cosmo.measure(str(tmp_path / "a.hdf5"), ngrid=2 * n, linear=False)
    dev, dev_half, _ = bench_cosmo.pk_deviation(tmp_path / "a.hdf5", ref, n)
    assert dev == 0.0 and dev_half == 0.0
    dev, dev_half, res = bench_cosmo.pk_deviation(tmp_path / "b.hdf5", ref, n)
    assert dev >= dev_half > 1.0  # the clustered copy: P at least doubled below k_N / 2
    assert res["k"].max() > np.pi * n / (box / 1000)  # bins beyond k_N exist and are left out


def test_plot_ratios_writes_a_figure(tmp_path):
    k = np.array([0.2, 0.5, 1.0, 2.0])
    out = tmp_path / "pk.png"
    bench_cosmo.plot_ratios([("a", k, np.ones(4)), ("b", k, 1 + 0.01 * k)], "ref", 2.0, str(out))
    assert out.stat().st_size > 0
