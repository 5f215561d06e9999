"""Pure functions of scripts/tradeoff.py: parsing, cache keys, Pareto front, equal-error
ratios, budget picks and the markdown tables (no gadfly run)."""

import math
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))

import tradeoff as T  # noqa: E402

CONFIG_OUT = """GADFLY_VERSION=0.1.0
GADFLY_GIT_HASH=99d84bfcaed5
GADFLY_CONFIG_NAME=mfm
GADFLY_DIM=3
GADFLY_KERNEL=CUBIC
GADFLY_HYDRO=MFM
GADFLY_RIEMANN=HLLC
"""

STDOUT = """gadfly 0.1.0 (git 99d84bfcaed5), 2 MPI ranks
Step      0  t=0            dt=0.0000e+00  active=2304       bins=55..56 (2) woken=0  wall=0.025s total=0.0s left~0.0s
MFM step 1: pairs 33672, SPH-like faces 0
Step      1  t=0.0046875    dt=4.6875e-03  active=2080       bins=55..56 (2) woken=3  wall=0.107s total=0.1s left~4.1s
Step     52  t=0.15         dt=4.6875e-03  active=2304       bins=0..0 (1) woken=1  wall=0.033s total=2.8s left~0.0s
END: reached TimeMax = 0.150000 after 53 steps
"""

ENERGY = """# time E_total E_kinetic E_thermal p_x p_y p_z mass
0 1.0 0 1.0 0 0 0 1
0.05 1.002 0 1 0 0 0 1
0.1 0.997 0 1 0 0 0 1
0.15 1.001 0 1 0 0 0 1
"""

CPU = """# Step, Time, CPUs, then per phase: name seconds-this-step seconds-total percent
Step 0, Time: 0, CPUs: 2
  domain             0.5        0.5   3.19%
  density            1.0        1.0  20.70%
  hydro              2.0        2.0  60.52%
Step 1, Time: 0.0046875, CPUs: 2
  density            0.25       1.25   5.38%
  hydro              0.5        2.5  86.62%
"""


def test_parse_config_and_mismatch():
    sw = T.parse_config("configuration:\n  " + CONFIG_OUT.replace("\n", "\n  "))
    assert sw["GADFLY_HYDRO"] == "MFM" and sw["GADFLY_GIT_HASH"] == "99d84bfcaed5"
    assert T.config_mismatch(sw, T.CONFIGS["mfm-hllc"]["expect"]) == []
    bad = T.config_mismatch(sw, T.CONFIGS["mfm-hll"]["expect"])
    assert bad == ["GADFLY_RIEMANN: want HLL, got HLLC"]
    assert "absent" in T.config_mismatch({}, {"GADFLY_DIM": "3"})[0]


def test_parse_progress_and_summary():
    steps = T.parse_progress(STDOUT)
    assert [s["step"] for s in steps] == [0, 1, 52]
    assert steps[1]["active"] == 2080 and steps[1]["woken"] == 3
    assert steps[1]["dt"] == pytest.approx(4.6875e-3) and steps[1]["wall"] == pytest.approx(0.107)
    s = T.progress_summary(steps)
    assert s == {"steps": 3, "updates": 2304 + 2080 + 2304, "woken": 4, "loop_s": 2.8,
                 "t_final": 0.15}
    assert T.progress_summary([])["updates"] == 0


def test_parse_energy():
    e = T.parse_energy(ENERGY)
    assert e["energy_entries"] == 4
    assert e["max_dE"] == pytest.approx(3e-3)
    assert e["final_dE"] == pytest.approx(1e-3)
    assert T.parse_energy("# header only\n")["max_dE"] is None


def test_cpu_totals():
    tot = T.cpu_totals(CPU)
    assert tot["density"] == pytest.approx(1.25) and tot["hydro"] == pytest.approx(2.5)
    assert tot["domain"] == pytest.approx(0.5)


def test_parse_loadavg():
    line = " 14:11:15 up  2:46,  0 user,  load average: 2.35, 1.32, 1.18"
    assert T.parse_loadavg(line) == (2.35, 1.32, 1.18)
    assert T.parse_loadavg("load averages: 1.00 2.00 3.00") == (1.0, 2.0, 3.0)
    assert T.parse_loadavg("nothing") is None


def test_run_key_includes_build():
    k1 = T.run_key("sod-m1.5", 16, "mfm-hll", 0.05, 2, "abc", "0123456789abcdef")
    k2 = T.run_key("sod-m1.5", 16, "mfm-hll", 0.05, 2, "abc", "fedcba9876543210")
    assert k1 == "sod-m1.5_n16_mfm-hll_cfl0.05_np2_abc_0123456789ab"
    assert k1 != k2


def test_sod_particles():
    assert T.sod_particles(16) == 18432
    assert T.sod_particles(8) == 2304


def test_pareto_front():
    pts = [(10, 0.05), (20, 0.02), (15, 0.06), (40, 0.02), (5, 0.1), (30, 0.01),
           (1, float("nan")), (0, 0.001)]
    front = T.pareto_front(pts)
    assert front == [4, 0, 1, 5]  # by time: 5 s, 10 s, 20 s, 30 s
    assert T.pareto_front([]) == []
    # ties: the faster of two equal errors only
    assert T.pareto_front([(2, 0.1), (1, 0.1)]) == [1]
    # tolerance: 1 % better is not better
    assert T.pareto_front([(1, 0.100), (2, 0.099), (3, 0.05)], rel_tol=0.02) == [0, 2]
    assert T.pareto_front([(1, 0.100), (2, 0.099), (3, 0.05)]) == [0, 1, 2]


def test_time_at_error_loglog():
    pts = [(10.0, 0.1), (100.0, 0.01)]
    assert T.time_at_error(pts, math.sqrt(0.1 * 0.01)) == pytest.approx(math.sqrt(1000.0))
    assert T.time_at_error(pts, 0.1) == pytest.approx(10.0)
    assert T.time_at_error(pts, 0.5) is None and T.time_at_error(pts, 0.001) is None
    # non-monotonic curve: earliest crossing
    assert T.time_at_error([(1, 0.2), (2, 0.05), (4, 0.2)], 0.1) == pytest.approx(2 ** 0.5)


def test_equal_error_ratio_interpolated():
    slow = [(20.0, 0.1), (200.0, 0.01)]
    fast = [(10.0, 0.1), (100.0, 0.01)]
    r = T.equal_error_ratio(slow, fast)
    assert r["method"] == "interpolated" and r["ratio"] == pytest.approx(2.0)


def test_equal_error_ratio_nearest():
    slow = [(30.0, 0.010), (60.0, 0.009)]
    fast = [(10.0, 0.030), (20.0, 0.020)]
    r = T.equal_error_ratio(slow, fast)
    assert r["method"] == "nearest points"
    assert r["ratio"] == pytest.approx(30.0 / 20.0)
    assert r["error_ratio"] == pytest.approx(0.5)
    assert T.equal_error_ratio([], fast)["ratio"] is None


def test_equal_error_ratio_flat_in_cfl_compares_fastest_runs():
    # errors independent of CFL (noise below the tolerance): the fastest run of each
    slow = [(100.0, 0.0200), (50.0, 0.0202), (25.0, 0.0201)]
    fast = [(80.0, 0.0300), (40.0, 0.0299), (20.0, 0.0301)]
    r = T.equal_error_ratio(slow, fast, rel_tol=0.02)
    assert r["method"] == "nearest points"
    assert (r["t_slow"], r["t_fast"]) == (25.0, 20.0)
    # a single point inside the other curve's range is interpolated against it
    r = T.equal_error_ratio([(30.0, 0.02)], [(10.0, 0.04), (40.0, 0.01)])
    assert r["method"] == "interpolated" and r["t_fast"] == pytest.approx(20.0)


def _rows(problem="sod-m1.5"):
    rows = []
    for c, base_t, err in (("sph-c6", 100.0, 0.02), ("mfm-hllc", 50.0, 0.02),
                           ("mfm-hll", 45.0, 0.021), ("mfm-exact", 50.0, 0.021)):
        for cfl, f in ((0.05, 4.0), (0.1, 2.0), (0.2, 1.0)):
            rows.append({"problem": problem, "n": 16, "config": c, "cfl": cfl, "ranks": 2,
                         "status": "ok", "wall": base_t * f, "steps": 100, "updates": 10 ** 6,
                         "us": base_t * f * 2, "us_hydro": 1.0,
                         "l1_density": err * (1 + 0.1 * cfl / 0.2 * (f == 1.0)),
                         "l1_velocity": 0.1, "l1_pressure": 0.05, "max_dE": 1e-5,
                         "final_dE": 1e-14, "load_before": [2.0, 2, 2], "load_after": [3.0, 3, 3]})
    rows.append({"problem": problem, "n": 16, "config": "mfm-c6", "cfl": 0.2, "ranks": 2,
                 "status": "failed", "wall": 3.0, "steps": 5, "updates": 10})
    return rows


def test_headline_and_pairs():
    rows = _rows()
    h = T.headline(rows)
    assert h["ratio"] == pytest.approx(2.0, rel=0.05)
    assert h["us_sph-c6"] == pytest.approx((800 + 400 + 200) / 3)
    assert len(h["equal_cfl"]) == 3
    hx = T.pair_ratios(rows, "mfm-hll", "mfm-exact")
    assert [q["wall"] for q in hx] == pytest.approx([0.9, 0.9, 0.9])


def test_budget_picks():
    pts = [(5.0, 0.1), (10.0, 0.05), (8.0, 0.2), (30.0, 0.01)]
    picks = T.budget_picks(pts, ["a", "b", "c", "d"])
    assert [p["label"] for p in picks] == ["a", "b", "d"]
    assert picks[0]["budget_max"] == math.inf and picks[1]["budget_max"] == 0.1
    assert picks[2]["budget_min"] == 0.01


def test_markdown_and_report():
    rows = _rows()
    md = T.markdown_table(rows, "sod")
    lines = md.splitlines()
    assert lines[0].startswith("| configuration | n | CFL |")
    assert len(lines) == 2 + len(rows)
    assert "MFM-C6/295 HLLC (failed)" in md
    assert "2.5" in lines[2]  # mean load of before/after
    text = T.report({"sod-m1.5": rows})
    assert "Pareto front" in text and "HLL / exact" in text and "interpolated" in text
    sed = T.markdown_table([dict(r, radius_error=0.02) for r in rows[:2]], "sedov")
    assert "R_peak err" in sed.splitlines()[0]


def test_select_prefers_current_build():
    recs = [{"problem": "sedov", "n": 24, "config": "mfm-hll", "cfl": 0.1, "ranks": 2,
             "sha256": "old", "finished": "2026-01-02", "status": "ok"},
            {"problem": "sedov", "n": 24, "config": "mfm-hll", "cfl": 0.1, "ranks": 2,
             "sha256": "new", "finished": "2026-01-01", "status": "ok"}]
    rows = T.select(recs, "sedov", 24, ["mfm-hll"], [0.1], 2, {"mfm-hll": {"sha256": "new"}})
    assert rows[0]["sha256"] == "new" and not rows[0]["stale"]
    rows = T.select(recs, "sedov", 24, ["mfm-hll"], [0.1], 2, {"mfm-hll": {"sha256": "x"}})
    assert rows[0]["sha256"] == "old" and rows[0]["stale"]


def test_needs_run():
    assert T.needs_run(None, False)
    assert T.needs_run({"status": "exe-changed"}, False)
    assert not T.needs_run({"status": "ok"}, True)
    assert not T.needs_run({"status": "failed"}, False)
    assert T.needs_run({"status": "failed"}, True)


def test_two_resolutions_give_an_interpolated_ratio():
    # Errors flat in CFL at one n (the usual case): only a second n gives equal errors.
    rows = []
    for c, t16, e16, t24, e24 in (("sph-c6", 100.0, 0.020, 400.0, 0.012),
                                  ("mfm-hllc", 30.0, 0.040, 150.0, 0.016)):
        for n, t, e in ((16, t16, e16), (24, t24, e24)):
            rows.append({"config": c, "n": n, "cfl": 0.2, "status": "ok", "wall": t,
                         "l1_density": e, "us": 1.0})
    h = T.headline(rows)
    assert h["method"] == "interpolated"
    assert 0.016 <= h["error"] <= 0.020
    assert h["ratio"] == pytest.approx(h["t_slow"] / h["t_fast"])
    text = T.report({"sod-m1.5": [dict(r, ranks=2) for r in rows]})
    assert "n = 16, 24" in text and "n 24 CFL 0.2" in text


def test_quick_matrix_is_small():
    a = T.build_parser().parse_args(["--quick"])
    assert a.quick
    assert len(T.QUICK["problems"]) * len(T.QUICK["configs"]) * len(T.QUICK["cfl"]) <= 4
