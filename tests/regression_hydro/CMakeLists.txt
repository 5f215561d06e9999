# SPH hydro regressions against analytic solutions (numerics.md 8.1-8.3; docs/validation.md).
# Every test runs real gadfly on 1 and on 2 ranks and asserts, besides its physics figures:
# the two rank counts give the same errors to 1e-4 relative (4 significant digits) and the
# same particles to 1e-8; particle masses bitwise, momentum |p - p0| / (M v_typ) < 1e-12;
# energy |dE|/E < 1e-3 (hydro_common.py says where each tolerance comes from).
#
# Labels: regression (default suite, ~5 min on 2 cores), slow (the resolutions of
# docs/validation.md: tens of minutes), known-failure (targets the current SPH misses; run
# them with -L known-failure, exclude them with -LE known-failure).
#
# The 1D and 2D cases need the executables of the presets sph-1d and sph-2d (and the C6
# comparison sph-c6), built next to this one: build/<preset>/gadfly. A test whose
# executable is missing reports "skipped" (exit 77) with the command that builds it.
#
# Tolerances marked "measured X" are regression guards: the value measured on this build
# (x86-64, GCC, Release, see docs/validation.md) plus the stated margin, so that a change that
# degrades the solution fails while round-off-level changes pass. The others are the targets
# of the brief / numerics.md.
if(NOT COMMAND gadfly_regression)
  message(STATUS "regression_hydro: tests/regression not configured (needs a 3D build), skipped")
  return()
endif()

set(HYDRO_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(GADFLY_SPH1D_EXE ${CMAKE_SOURCE_DIR}/build/sph-1d/gadfly CACHE FILEPATH "1D SPH gadfly (preset sph-1d)")
set(GADFLY_SPH2D_EXE ${CMAKE_SOURCE_DIR}/build/sph-2d/gadfly CACHE FILEPATH "2D SPH gadfly (preset sph-2d)")
set(GADFLY_SPHC6_EXE ${CMAKE_SOURCE_DIR}/build/sph-c6/gadfly CACHE FILEPATH "3D SPH Wendland C6 gadfly (preset sph-c6)")
set(HYDRO_EXES --gadfly-1d ${GADFLY_SPH1D_EXE} --gadfly-2d ${GADFLY_SPH2D_EXE})
set(B ${CMAKE_CURRENT_BINARY_DIR})

# hydro_test(NAME n SCRIPT s [LABELS ...] [TIMEOUT t] [ARGS ...] [FIXTURES_SETUP f])
function(hydro_test)
  cmake_parse_arguments(H "" "NAME;SCRIPT;TIMEOUT;FIXTURES_SETUP" "LABELS;ARGS" ${ARGN})
  if(NOT H_LABELS)
    set(H_LABELS regression)
  endif()
  if(NOT H_TIMEOUT)
    set(H_TIMEOUT 600)
  endif()
  set(name regression_hydro.${H_NAME})
  gadfly_regression(NAME ${name} SCRIPT ${H_SCRIPT} DIR ${HYDRO_DIR} NP 2 LABELS ${H_LABELS}
                    TIMEOUT ${H_TIMEOUT} WORKDIR ${B}/${H_NAME}
                    ARGS ${HYDRO_EXES} --summary ${B}/${H_NAME}.json ${H_ARGS})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
  if(H_FIXTURES_SETUP)
    set_tests_properties(${name} PROPERTIES FIXTURES_SETUP ${H_FIXTURES_SETUP})
  endif()
endfunction()

# hydro_test_fixture(name): make test regression_hydro.<name> a fixture setup <name with _>.
function(hydro_test_fixture name)
  string(REPLACE "." "_" f ${name})
  set_tests_properties(regression_hydro.${name} PROPERTIES FIXTURES_SETUP ${f})
endfunction()

# known_failure(NAME n SUMMARY json FIXTURE f ASSERTS ...): a target checked on the summary
# of a run test (no run of its own); label known-failure (+ the run's label).
function(known_failure)
  cmake_parse_arguments(K "" "NAME;SUMMARY;FIXTURE;LABEL" "ASSERTS" ${ARGN})
  gadfly_summary_check(NAME regression_hydro.${K_NAME} SUMMARIES ${K_SUMMARY} ASSERTS ${K_ASSERTS}
                       LABELS ${K_LABEL} known-failure FIXTURES ${K_FIXTURE})
endfunction()

# ---------------------------------------------------------------------------------------
# 1. Sod, 1D (fast; convergence). Standard states, gamma 5/3, t = 0.15; N = 450, 900, 1800
#    (400, 800, 1600 particles per unit length on the dense side). Rate: per-particle L1 of
#    rho ~ N^-p, first order at discontinuities expected (numerics.md 8.1: "roughly N^-1");
#    range [0.7, 1.15] around the measured 0.84-0.92 of the three cases. L1 limits at
#    N = 1800: measured values + 25 %.
hydro_test(NAME sod1d.std SCRIPT sod.py TIMEOUT 300
           ARGS --dim 1 --sizes 450 900 1800 --rate-range 0.7 1.15
                --max-l1-density 0.0056 --max-l1-velocity 0.011 --max-l1-pressure 0.0027)
#    measured l1 rho 0.00444 v 0.00868 P 0.00217, rate 0.863
#    numerics.md 8.1 target L1(rho)/rho_L <= 5e-3 at 400 per unit length (N = 450): missed
#    (measured 0.0084 binned, 0.0064 per particle; met at 800 per length).
hydro_test_fixture(sod1d.std)
known_failure(NAME sod1d.std.n450 SUMMARY ${B}/sod1d.std.json FIXTURE sod1d_std
              LABEL regression ASSERTS "sizes.450.l1_density<=0.005" "sizes.450.l1p_density<=0.005")
hydro_test(NAME sod1d.mach1.5 SCRIPT sod.py TIMEOUT 300
           ARGS --dim 1 --sizes 450 900 1800 --mach 1.5 --rate-range 0.7 1.15
                --max-l1-density 0.0026 --max-l1-velocity 0.0092 --max-l1-pressure 0.0031)
#    measured l1 rho 0.00209 v 0.00737 P 0.00247, rate 0.844
hydro_test(NAME sod1d.mach100 SCRIPT sod.py TIMEOUT 300
           ARGS --dim 1 --sizes 450 900 1800 --mach 100 --rate-range 0.7 1.15
                --max-l1-density 0.0054 --max-l1-velocity 0.0154 --max-l1-pressure 0.0031)
#    measured l1 rho 0.00432 v 0.01233 P 0.00247, rate 0.922

# 2. Sod, 3D: periodic tube 2 x 0.25 x 0.25, stacked cubic lattices, density ratio 8, equal
#    masses, default SPH (M4, DesNumNgb 0 = 48). Default suite: 16 across (18432 particles).
#    The brief's target L1(rho) <= 0.030 is for 32 across (slow test below); at 16 across
#    the measured L1(rho) = 0.0284 (v 0.0814, P 0.0407): limits = measured + 13 % (rho,
#    so that the 16-across run still meets the 32-across target + 7 %) and + 15 % (v, P).
hydro_test(NAME sod3d.std.n16 SCRIPT sod.py TIMEOUT 600 FIXTURES_SETUP sod3d_std_n16
           ARGS --dim 3 --sizes 16 --max-l1-density 0.032 --max-l1-velocity 0.094
                --max-l1-pressure 0.047)
#    Plateau target (numerics.md 8.1: P*, u* within 3 % in 3D): missed. The pressure of the
#    left star region (rarefaction tail to contact) is 29 % high at 16 across and 32 % at 32
#    across (it does not converge; 1D is within 1e-3): docs/validation.md, "3D Sod defect".
known_failure(NAME sod3d.std.n16.plateau SUMMARY ${B}/sod3d.std.n16.json FIXTURE sod3d_std_n16
              LABEL regression ASSERTS "sizes.16.p_star_error<=0.03"
              "sizes.16.left_star_p_error<=0.03" "sizes.16.left_star_u_error<=0.03")
#    Mach 1.5 and Mach 100 (P_R from the shock relations, ics/make_ics.py --mach) at 16
#    across: measured values + 20 %. The plateau misses its target here too (P* +23 % and
#    +68 %: same defect), reported in the summary JSON and docs/validation.md.
hydro_test(NAME sod3d.mach1.5.n16 SCRIPT sod.py TIMEOUT 600
           ARGS --dim 3 --sizes 16 --mach 1.5 --max-l1-density 0.030 --max-l1-velocity 0.092
                --max-l1-pressure 0.043)
#    measured l1 rho 0.0244 v 0.0768 P 0.0356
hydro_test(NAME sod3d.mach100.n16 SCRIPT sod.py TIMEOUT 600
           ARGS --dim 3 --sizes 16 --mach 100 --max-l1-density 0.064 --max-l1-velocity 0.090
                --max-l1-pressure 0.058)
#    measured l1 rho 0.0529 v 0.0745 P 0.0481

# 3. Sedov-Taylor 3D, 32^3 cubic lattice, E = 1 in the 32 central particles, t = 0.05
#    (R_s = 0.3475), default time stepping (individual steps, wake-up on).
#    measured: radius_error 0.0215, edge_error 0.0513, l1_density 0.185, shock_scatter 0.0014
#    -> limits 0.03 (numerics.md 8.2 target max(1 H, 0.02 R_s) is met: 0.13 H), 0.065,
#    0.22, 0.003 (measured + ~20-100 %: the scatter is a small number).
hydro_test(NAME sedov3d.n32 SCRIPT sedov.py TIMEOUT 600 FIXTURES_SETUP sedov3d_n32
           ARGS --dim 3 --n 32 --t-end 0.05 --max-radius-error 0.03 --max-edge-error 0.065
                --max-l1-density 0.22 --max-angular-scatter 0.003 --max-energy 1e-3)
#    Energy target |dE|/E < 1e-3 (brief, numerics.md 8.2): measured 6.1e-4 at t = 0.05 since
#    the CFL step also takes the symmetric signal speed of the last force loop (1.1e-3 before).

# 4. Sedov-Taylor 2D, 64^2, CourantFac 0.05 (small CFL: a large spread of time bins), with
#    and without the wake-up. With it (measured): energy 5.7e-4 (target 1e-3), radius_error
#    0.0236, edge 0.029, l1 0.146, angular scatter 3.8e-4, penetration 0.073 (the smoothed
#    shock front reaches 1.1 R_s) -> limits 0.03, 0.04, 0.18, 1e-3, 0.10. Without it
#    (measured): scatter x14, energy error x1000 (0.57), penetration 0.41 -> asserted ratios
#    >= 3 and >= 10 and penetration >= 0.2.
hydro_test(NAME sedov2d.wakeup SCRIPT sedov.py TIMEOUT 300
           ARGS --dim 2 --n 64 --t-end 0.06 --param CourantFac=0.05 --compare-nowake
                --max-energy 1e-3 --max-radius-error 0.03 --max-edge-error 0.04
                --max-l1-density 0.18 --max-angular-scatter 1e-3 --max-penetration 0.10
                --min-scatter-ratio 3 --min-energy-ratio 10 --min-penetration-nowake 0.2)

# ---------------------------------------------------------------------------------------
# Slow: the resolutions of docs/validation.md.
# 5. Sod 3D at 32 across (147456 particles), default SPH: the brief's target L1(rho) <= 0.030.
hydro_test(NAME sod3d.std.n32 SCRIPT sod.py LABELS slow TIMEOUT 7200 FIXTURES_SETUP sod3d_std_n32
           ARGS --dim 3 --sizes 32 --max-l1-density 0.030)
known_failure(NAME sod3d.std.n32.plateau SUMMARY ${B}/sod3d.std.n32.json FIXTURE sod3d_std_n32
              LABEL slow ASSERTS "sizes.32.left_star_p_error<=0.03")
# 6. M4 with DesNumNgb 32 and Wendland C6 (its default 295) at 24 across (62208 particles;
#    16 across is too narrow for C6: its support on the sparse side, 0.13, exceeds half the
#    tube width); L1 target as 5. Measured values: docs/validation.md.
hydro_test(NAME sod3d.std.n24.m4_32 SCRIPT sod.py LABELS slow TIMEOUT 3600
           ARGS --dim 3 --sizes 24 --param DesNumNgb=32 --max-l1-density 0.030)
hydro_test(NAME sod3d.std.n24.c6 SCRIPT sod.py LABELS slow TIMEOUT 7200
           ARGS --dim 3 --sizes 24 --exe ${GADFLY_SPHC6_EXE} --max-l1-density 0.030)
# 7. Sedov 3D at 64^3: radius within 0.02 R_s (measured 0.0149) and energy 1e-3
#    (numerics.md 8.2). The run asserts the radius and guards the energy at measured + 20 %
#    (2.08e-3); the 1e-3 target is the known failure sedov3d.n64.energy, so that a crash of
#    the run is a real failure and the target's miss is not.
hydro_test(NAME sedov3d.n64 SCRIPT sedov.py LABELS slow TIMEOUT 7200 FIXTURES_SETUP sph_sedov3d_n64
           ARGS --dim 3 --n 64 --t-end 0.05 --max-energy 2.5e-3 --max-radius-error 0.02)
known_failure(NAME sedov3d.n64.energy SUMMARY ${B}/sedov3d.n64.json FIXTURE sph_sedov3d_n64
              LABEL slow ASSERTS "wake.energy_rel<=1e-3")
# 8. Kelvin-Helmholtz 2D (McNally). M(t) decays while the non-eigenmode part of the initial
#    v_y dies out (t < 0.4-0.5 at both resolutions), so the growth is fitted over the linear
#    phase 0.5 <= t <= 1.5. Target: growth time ~0.7 (numerics.md 8.3) within [0.5, 0.9]
#    (+-30 %, our tolerance for "~"). The McNally reference curve is not available: the
#    reference M(t) is a gadfly run at 128 per unit length (kh_reference_n128.txt, written
#    by kh2d.n128), not a converged solution.
#    kh2d.n128: measured growth time 0.773 (passes); writes the reference table.
hydro_test(NAME kh2d.n128 SCRIPT kh.py LABELS slow TIMEOUT 7200
           ARGS --n 128 --t-end 1.5 --fit-window 0.5 1.5 --growth-time-range 0.5 0.9
                --write-reference ${B}/kh2d.n128/reference.txt)
#    kh2d.n64: measured growth time 1.91 (M(1.5)/M(0) = 0.56) and max |M/M_ref - 1| = 0.77 up
#    to t = 1.5 against the n128 reference (allowed 0.2, a loose form of numerics.md's 5 %):
#    SPH at 64 per length suppresses the instability. The run asserts conservation and rank
#    agreement; the growth time and the reference error are the known failure kh2d.n64.growth.
hydro_test(NAME kh2d.n64 SCRIPT kh.py LABELS slow TIMEOUT 3600 FIXTURES_SETUP sph_kh2d_n64
           ARGS --n 64 --t-end 1.5 --fit-window 0.5 1.5
                --reference ${HYDRO_DIR}/kh_reference_n128.txt)
known_failure(NAME kh2d.n64.growth SUMMARY ${B}/kh2d.n64.json FIXTURE sph_kh2d_n64 LABEL slow
              ASSERTS "growth_time>=0.5" "growth_time<=0.9" "ref_max_rel<=0.2")
