"""The make_ics.py command line: every subcommand and the common options."""

import os
import subprocess
import sys

import h5py
import numpy as np
import pytest

from gadfly_ics.cli import build_parser, main

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

CASES = [
    (["lattice", "--dim", "2", "--n", "8", "--lattice", "hcp"], 8 * 10),
    (["lattice", "--npart", "64", "--ptype", "1"], 64),
    (["perturbed-lattice", "--n", "4", "--amplitude", "0.2", "--seed", "7"], 64),
    (["plummer", "--npart", "300", "--box", "10"], 300),
    (["sod", "--n-dense", "4"], 4 * 4 * 16 + 2 * 2 * 8),
    (["sod", "--dim", "1", "--npart", "90", "--gamma", "7/5", "--mach", "3"], 90),
    (["sedov", "--dim", "2", "--n", "8"], 64),
    (["kh", "--n", "16", "--method", "stretch"], 16 * 24),
]


@pytest.mark.parametrize("argv,count", CASES, ids=[c[0][0] + str(i) for i, c in enumerate(CASES)])
def test_subcommands(tmp_path, argv, count):
    out = str(tmp_path / "ic")
    assert main(argv + ["-o", out, "-q"]) == 0
    with h5py.File(out + ".hdf5", "r") as f:
        assert int(np.sum(f["Header"].attrs["NumPart_Total"])) == count
        assert f["ICInfo"].attrs["Command"].decode().startswith("make_ics.py " + argv[0])


def test_gamma_fraction_and_mach(tmp_path):
    out = str(tmp_path / "s")
    main(["sod", "--dim", "1", "--npart", "90", "--gamma", "7/5", "--mach", "2", "-o", out, "-q"])
    with h5py.File(out + ".hdf5", "r") as f:
        assert f["ICInfo"].attrs["Gamma"] == pytest.approx(1.4)
        assert f["ICInfo"].attrs["PressureRight"] == pytest.approx(5.9240e-2, abs=0.5e-6)


def test_num_files_swift_hsml(tmp_path, capsys):
    out = str(tmp_path / "p")
    main(["plummer", "--npart", "100", "--num-files", "2", "--swift", "--hsml", "-o", out])
    text = capsys.readouterr().out
    assert "wrote 2 file(s)" in text and "PartType0 (gas): 100 particles" in text
    for k in range(2):
        with h5py.File(f"{out}.{k}.hdf5", "r") as f:
            assert f["Header"].attrs["BoxSize"].shape == (3,)
            assert "SmoothingLength" in f["PartType0"]


@pytest.mark.parametrize("argv", [
    ["sod", "--pr", "0.1", "--mach", "2"],
    ["sod", "--dim", "1", "--npart", "100"],
    ["lattice", "--npart", "10"],
    ["sedov", "--gamma", "abc"],
    ["lattice", "--num-files", "0"],
])
def test_errors_exit_with_usage(tmp_path, argv):
    with pytest.raises(SystemExit) as e:
        main(argv + ["-o", str(tmp_path / "x"), "-q"])
    assert e.value.code == 2


def test_parser_lists_all_subcommands():
    text = build_parser().format_help()
    for name in ("lattice", "perturbed-lattice", "plummer", "sod", "sedov", "kh"):
        assert name in text


def test_script_runs_without_pythonpath(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run([sys.executable, os.path.join(ROOT, "ics", "make_ics.py"), "sedov",
                        "--n", "8", "-o", str(tmp_path / "sedov")], capture_output=True,
                       text=True, env=env, cwd=str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert "NInject = 32" in r.stdout and os.path.isfile(tmp_path / "sedov.hdf5")
