"""check_summaries.py: the outcomes of a regular check and of a known failure (pytest, run by
ctest python.pytest)."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).with_name("check_summaries.py")


def run(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    summary = tmp_path / "run.json"
    summary.write_text(json.dumps({"sizes": {"16": {"l1": 0.02, "p_star": 0.06}}}))
    return subprocess.run([sys.executable, str(SCRIPT), str(summary), *args],
                          capture_output=True, text=True)


def test_regular_check_passes_and_fails(tmp_path):
    assert run(tmp_path, "--assert", "sizes.16.l1<=0.03").returncode == 0
    assert run(tmp_path, "--assert", "sizes.16.l1<=0.01").returncode == 1
    assert run(tmp_path, "--assert", "sizes.16.nothing<=1").returncode == 1


def test_known_failure_passes_while_missed(tmp_path):
    r = run(tmp_path, "--known-failure", "--assert", "sizes.16.l1<=0.03",
            "--assert", "sizes.16.p_star<=0.03")
    assert r.returncode == 0 and "still missed" in r.stdout


def test_known_failure_that_is_met_is_reported(tmp_path):
    r = run(tmp_path, "--known-failure", "--assert", "sizes.16.p_star<=0.1")
    assert r.returncode == 1 and "NOW PASSES" in r.stdout


def test_known_failure_with_a_missing_figure_or_file_fails(tmp_path):
    r = run(tmp_path, "--known-failure", "--assert", "sizes.16.p_star<=0.03",
            "--assert", "sizes.16.lost_key<=1")
    assert r.returncode == 1 and "missing" in r.stdout
    r = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "absent.json"),
                        "--known-failure", "--assert", "a<=1"], capture_output=True, text=True)
    assert r.returncode == 1 and "missing" in r.stdout
