# MFM regressions (numerics.md 4, 5.4, 8.1-8.3, 8.12; docs/validation.md, section "MFM").
#
# Every test runs real gadfly built with GADFLY_HYDRO=MFM (presets mfm, mfm-1d, mfm-2d) through
# mfm_case.py, which runs a driver - the SPH drivers of tests/regression_hydro (sod.py,
# sedov.py, kh.py) with MFM arguments, or soundwave.py here - and then asserts on every run:
#   * the largest relative energy error of the flux exchange ("MFM totals" line) <= 1e-10,
#     the per-step target of the exact pairwise exchange (numerics.md 5.4; round-off, measured
#     1e-16 to 1e-12), outside the steps where the dual-energy switch or the u floor fired (they
#     change u by design, numerics.md 4.11);
#   * |E(t) - E(0)| / E(0) <= 1e-10 at the snapshot times (numerics.md 8.2: "to round-off
#     (<1e-10) in B-exact"). Only there: a snapshot ends a timeline segment, where nothing is
#     prepaid; between them energy.txt holds the synchronised state, conserved only to
#     time-integration accuracy (measured 1e-6 to 6e-4, which the drivers' SPH-style
#     --max-energy 1e-3 still checks over the whole history);
# and it records the safeguard counters, the time bins and the np1-vs-np2 differences in
# <test>.mfm.json. The drivers assert their physics figures, masses bitwise, momentum to 1e-12
# (hydro_common.py) and the rank agreement of their error figures to 1e-4.
#
# All runs use CourantFac 0.2 (MFM: dt = C dx / (v_sig/2), dx = V^(1/D); GIZMO's "standard
# maximum" for tests, numerics.md 0.1) and DesNumNgb 0 (32 / 16 / 4 neighbours in 3D/2D/1D).
#
# Labels: regression (default suite, ~4 min on 2 cores), slow (higher resolutions),
# known-failure (targets MFM misses today: they read the summary of a run test, no run of
# their own; run them with -L known-failure, leave them out with -LE known-failure).
#
# Tolerances marked "measured X" are regression guards: the value measured on this build
# (x86-64, GCC, Release, docs/validation.md) plus the stated margin. The others are targets of
# numerics.md or of the brief.
#
# Particle-level rank agreement: MFM's np1 and np2 runs differ by 1e-7 to 2e-3 (dv / v_max) in
# the 1D/2D shock tests and Sedov 32^3, where SPH gives 1e-12: a round-off difference of the
# domain decomposition (order of sums) flips a discrete decision of the MFM (limiter, Riemann
# fall-back, wake-up, u floor) near a discontinuity. In the 3D Sod tube and Sedov 64^3 they
# differ by O(1): the flow is chaotic at the particle scale (a 1e-16 perturbation of the ICs on
# 1 rank gives the same spread; docs/validation.md). Each test asserts its measured value x 10
# (--particle-rtol), and 1 where the differences are O(1) (the ensemble spread of the 3D Sod
# tube, 0.57, with a margin); the 1e-8 of the SPH tests is the known-failure test
# rank_agreement.particles.
if(NOT COMMAND gadfly_regression)
  message(STATUS "regression_mfm: tests/regression not configured (needs a 3D build), skipped")
  return()
endif()

set(MFM_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(HYDRO_DRIVERS ${CMAKE_CURRENT_SOURCE_DIR}/../regression_hydro)
set(GADFLY_MFM_EXE ${CMAKE_SOURCE_DIR}/build/mfm/gadfly CACHE FILEPATH "3D MFM gadfly (preset mfm)")
set(GADFLY_MFM1D_EXE ${CMAKE_SOURCE_DIR}/build/mfm-1d/gadfly CACHE FILEPATH "1D MFM gadfly (preset mfm-1d)")
set(GADFLY_MFM2D_EXE ${CMAKE_SOURCE_DIR}/build/mfm-2d/gadfly CACHE FILEPATH "2D MFM gadfly (preset mfm-2d)")
set(B ${CMAKE_CURRENT_BINARY_DIR})

# mfm_test(NAME n DRIVER d DIM 1|2|3 [LABELS ...] [TIMEOUT t] [FIXTURES_SETUP f]
#          [CASE_ARGS ...] [ARGS ...]): CASE_ARGS go to mfm_case.py, ARGS to the driver.
function(mfm_test)
  cmake_parse_arguments(M "" "NAME;DRIVER;DIM;TIMEOUT;FIXTURES_SETUP" "LABELS;ARGS;CASE_ARGS" ${ARGN})
  if(NOT M_LABELS)
    set(M_LABELS regression)
  endif()
  if(NOT M_TIMEOUT)
    set(M_TIMEOUT 600)
  endif()
  if(M_DIM EQUAL 1)
    set(exe ${GADFLY_MFM1D_EXE})
    set(preset mfm-1d)
    set(exe_args --gadfly-1d ${exe})
  elseif(M_DIM EQUAL 2)
    set(exe ${GADFLY_MFM2D_EXE})
    set(preset mfm-2d)
    set(exe_args --gadfly-2d ${exe})
  else()
    set(exe ${GADFLY_MFM_EXE})
    set(preset mfm)
    set(exe_args --exe ${exe})
  endif()
  set(name regression_mfm.${M_NAME})
  gadfly_regression(NAME ${name} SCRIPT mfm_case.py DIR ${MFM_DIR} NP 2 LABELS ${M_LABELS}
                    TIMEOUT ${M_TIMEOUT} WORKDIR ${B}/${M_NAME}
                    ARGS --driver ${M_DRIVER} --require ${exe} ${preset}
                         --mfm-summary ${B}/${M_NAME}.mfm.json ${M_CASE_ARGS}
                         -- ${exe_args} --summary ${B}/${M_NAME}.json --param CourantFac=0.2
                         ${M_ARGS})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
  if(M_FIXTURES_SETUP)
    set_tests_properties(${name} PROPERTIES FIXTURES_SETUP ${M_FIXTURES_SETUP})
  endif()
endfunction()

# mfm_summary_check(NAME n FIXTURES f... SUMMARIES json... ASSERTS ... [LABELS l...]): targets
# checked on the summaries of run tests (gadfly_summary_check of tests/regression),
# no run of their own. mfm_known_failure(...): the same with the label known-failure added
# (a target MFM misses today; LABEL: the run's label, regression or slow).
function(mfm_summary_check)
  cmake_parse_arguments(K "" "NAME" "FIXTURES;SUMMARIES;ASSERTS;LABELS" ${ARGN})
  if(NOT K_LABELS)
    set(K_LABELS regression)
  endif()
  gadfly_summary_check(NAME regression_mfm.${K_NAME} SUMMARIES ${K_SUMMARIES} ASSERTS ${K_ASSERTS}
                       LABELS ${K_LABELS} FIXTURES ${K_FIXTURES})
endfunction()
function(mfm_known_failure)
  cmake_parse_arguments(K "" "NAME;LABEL" "FIXTURES;SUMMARIES;ASSERTS" ${ARGN})
  if(NOT K_LABEL)
    set(K_LABEL regression)
  endif()
  mfm_summary_check(NAME ${K_NAME} FIXTURES ${K_FIXTURES} SUMMARIES ${K_SUMMARIES}
                    ASSERTS ${K_ASSERTS} LABELS ${K_LABEL} known-failure)
endfunction()

# =======================================================================================
# Default suite (label regression)
# ---------------------------------------------------------------------------------------
# 1. Sod 1D (numerics.md 8.1), periodic tube [0, 2], equal masses, gamma 5/3, t = 0.15, the
#    drivers and checkers of the SPH tests. Standard states at N = 450, 900, 1800 (400, 800,
#    1600 per unit length on the dense side): per-particle L1(rho) ~ N^-p, p in [0.7, 1.15]
#    (first order at discontinuities, numerics.md 8.1; measured 0.90); L1 at N = 1800:
#    measured + 25 %; plateau P* within 1 % (numerics.md 8.1, 1D; measured 4e-5).
#    measured (N = 1800): l1 rho 0.00410 v 0.00606 P 0.00170; particles np1/np2 3.8e-5
mfm_test(NAME sod1d.std DRIVER ${HYDRO_DRIVERS}/sod.py DIM 1 TIMEOUT 600 FIXTURES_SETUP mfm_sod1d_std
         ARGS --dim 1 --sizes 450 900 1800 --rate-range 0.7 1.15 --max-l1-density 0.0052
              --max-l1-velocity 0.0076 --max-l1-pressure 0.0022 --max-plateau-error 0.01
              --particle-rtol 4e-4)
#    numerics.md 8.1 target L1(rho)/rho_L <= 5e-3 at 400 per unit length (N = 450): missed by
#    MFM as by SPH (measured 0.0069 binned, 0.0061 per particle; SPH 0.0084, 0.0064).
mfm_known_failure(NAME sod1d.std.n450 FIXTURES mfm_sod1d_std SUMMARIES ${B}/sod1d.std.json
                  ASSERTS "sizes.450.l1_density<=0.005" "sizes.450.l1p_density<=0.005")
#    Mach 1.5 and Mach 100 (P_R from the shock relations) at N = 450, 900 (the default suite's
#    time; N = 1800 in the slow tests): L1 at N = 900 measured + 25 %, the rate over 400-800
#    per length in [0.7, 1.15] (measured 0.89, 0.98), plateau within 1 % (measured 2.5e-4,
#    5.5e-4).
#    measured (N = 900): mach1.5 l1 rho 0.00385 v 0.00846 P 0.00347; mach100 rho 0.00557
#    v 0.0154 P 0.00336; particles np1/np2 1.3e-6, 6.7e-7
mfm_test(NAME sod1d.mach1.5 DRIVER ${HYDRO_DRIVERS}/sod.py DIM 1 TIMEOUT 300
         FIXTURES_SETUP mfm_sod1d_mach1.5
         ARGS --dim 1 --sizes 450 900 --mach 1.5 --rate-range 0.7 1.15 --max-l1-density 0.0048
              --max-l1-velocity 0.0106 --max-l1-pressure 0.0043 --max-plateau-error 0.01
              --particle-rtol 1.3e-5)
mfm_test(NAME sod1d.mach100 DRIVER ${HYDRO_DRIVERS}/sod.py DIM 1 TIMEOUT 300
         FIXTURES_SETUP mfm_sod1d_mach100
         ARGS --dim 1 --sizes 450 900 --mach 100 --rate-range 0.7 1.15 --max-l1-density 0.0070
              --max-l1-velocity 0.0193 --max-l1-pressure 0.0042 --max-plateau-error 0.01
              --particle-rtol 7e-6)
#    Contact pressure blip < 5 % (MFM) and post-shock velocity oscillation < 2 % of u*
#    (numerics.md 8.1; the checker's plateau_p_dev, plateau_u_dev) at the finest size: met.
#    measured: std (N = 1800) 0.47 %, 0.07 %; mach1.5 (900) 3.5 %, 0.23 %; mach100 (900)
#    1.4 %, 0.59 % (at N = 450, 400 per length, the blip is 5.2 %, 4.5 %, 2.0 %).
mfm_summary_check(NAME sod1d.contact FIXTURES mfm_sod1d_std
                  SUMMARIES ${B}/sod1d.std.json
                  ASSERTS "sizes.1800.plateau_p_dev<0.05" "sizes.1800.plateau_u_dev<0.02")
mfm_summary_check(NAME sod1d.mach.contact FIXTURES mfm_sod1d_mach1.5 mfm_sod1d_mach100
                  SUMMARIES ${B}/sod1d.mach1.5.json ${B}/sod1d.mach100.json
                  ASSERTS "sizes.900.plateau_p_dev<0.05" "sizes.900.plateau_u_dev<0.02")

# 2. Sod 3D: periodic tube 2 x 0.25 x 0.25, stacked cubic lattices 16 across (18432
#    particles), density ratio 8, equal masses. L1: measured + 15 %.
#    measured (np1 / np2): l1 rho 0.0286 / 0.0288, v 0.0467 / 0.0460, P 0.0269 / 0.0266 (SPH
#    0.0284, 0.0814, 0.0407); limits: the larger + 15 %. The np1 and np2 runs differ at the
#    particle level by O(1) (dx/L 0.12, dv/vmax 0.55) and their figures by ~1 % (L1) to 20 %
#    (the small u* error): the 3D MFM shock tube is chaotic at the particle scale, a 1e-16
#    perturbation of the ICs on 1 rank gives the same spread (docs/validation.md). So the run
#    tests assert the agreement that this spread allows, with a margin: L1 figures to 5 %
#    relative (np1/np2 measured 1.2 %, Mach 100 2.0 %), the star-state errors to 0.02 absolute
#    (measured P* 6.2 % against 5.3 %, Mach 100 u* 0.1 % against 0.4 %), particles to 1 (dx/L
#    0.12, dv/vmax 0.57, drho/rho 0.36, as in the ensemble of perturbed 1-rank runs); the 1e-4
#    of SPH is the known failure rank_agreement.sod3d.
mfm_test(NAME sod3d.std.n16 DRIVER ${HYDRO_DRIVERS}/sod.py DIM 3 TIMEOUT 900
         FIXTURES_SETUP mfm_sod3d_std_n16
         ARGS --dim 3 --sizes 16 --max-l1-density 0.033 --max-l1-velocity 0.054
              --max-l1-pressure 0.031 --rank-rtol 0.05 --rank-atol 0.02 --particle-rtol 1)
#    numerics.md 8.1, 3D: plateau P*, u* within 3 %: missed for P (measured P* 6.2 %,
#    left-star P 7.6 %, u 3.4 %; u* 1.4 %; SPH: left-star P +29 %).
mfm_known_failure(NAME sod3d.std.n16.plateau FIXTURES mfm_sod3d_std_n16
                  SUMMARIES ${B}/sod3d.std.n16.json
                  ASSERTS "sizes.16.p_star_error<=0.03" "sizes.16.u_star_error<=0.03"
                          "sizes.16.left_star_p_error<=0.03" "sizes.16.left_star_u_error<=0.03")
#    numerics.md 8.1: contact pressure blip < 5 % (MFM) and post-shock velocity oscillation
#    < 2 % of u*: missed in 3D (measured 10.8 %, 7.3 %; the star region carries transverse
#    velocities of rms 0.069 = 8 % of u*, and rho, P, u overshoot by 3-6 % at the rarefaction
#    head; 1D: 0.5 %, 0.07 % at N = 1800, test sod1d.contact).
mfm_known_failure(NAME sod3d.std.n16.contact FIXTURES mfm_sod3d_std_n16
                  SUMMARIES ${B}/sod3d.std.n16.json
                  ASSERTS "sizes.16.plateau_p_dev<0.05" "sizes.16.plateau_u_dev<0.02")
#    Mach 100 (the hard one for the Riemann chain and positivity; Mach 1.5 is slow below).
#    measured (np1 / np2): l1 rho 0.0318 / 0.0323, v 0.0643 / 0.0639, P 0.0245 / 0.0249 (SPH
#    0.0529, 0.0745, 0.0481); limits: the larger + 15 %; rank agreement recorded only, as
#    above. Plateau (known-failure): P* 2.3 % (SPH +68 %) but left-star P 3.8 %, contact blip
#    5.6 %, post-shock oscillation 2.1 % (targets 3, 3, 5, 2 %).
mfm_test(NAME sod3d.mach100.n16 DRIVER ${HYDRO_DRIVERS}/sod.py DIM 3 TIMEOUT 900
         FIXTURES_SETUP mfm_sod3d_mach100_n16
         ARGS --dim 3 --sizes 16 --mach 100 --max-l1-density 0.037 --max-l1-velocity 0.074
              --max-l1-pressure 0.029 --rank-rtol 0.05 --rank-atol 0.02 --particle-rtol 1)
mfm_known_failure(NAME sod3d.mach100.n16.plateau FIXTURES mfm_sod3d_mach100_n16
                  SUMMARIES ${B}/sod3d.mach100.n16.json
                  ASSERTS "sizes.16.p_star_error<=0.03" "sizes.16.left_star_p_error<=0.03"
                          "sizes.16.plateau_p_dev<0.05" "sizes.16.plateau_u_dev<0.02")
mfm_known_failure(NAME rank_agreement.sod3d FIXTURES mfm_sod3d_std_n16 mfm_sod3d_mach100_n16
                  SUMMARIES ${B}/sod3d.std.n16.mfm.json ${B}/sod3d.mach100.n16.mfm.json
                  ASSERTS "worst.rank_error_diff<=1e-4")

# 3. Sedov-Taylor 3D, 32^3 cubic lattice, E = 1 in the 32 central particles, t = 0.05
#    (R_s = 0.3475), individual steps with the wake-up. Radius of the density peak: numerics.md
#    8.2 target max(1 H, 0.02 R_s) = H = 0.062 = 0.18 R_s at 32^3: met.
#    measured: radius_error 0.0594 (0.34 H; SPH 0.0215), edge 0.0337 (SPH 0.051), l1 0.233
#    (SPH 0.185), peak density 2.17 (SPH 2.07), angular scatter 7.1e-4 (SPH 1.4e-3),
#    penetration 0.031, energy 9.6e-14 / 2.8e-13 (np1 / np2) at t_end (history 1.05e-3),
#    particles np1/np2 9.8e-13; limits: + 25 % (radius, edge, l1), 1.2e-3 (scatter), energy
#    at t_end 1e-10 (numerics.md 8.2, B-exact: round-off). --max-energy bounds the energy.txt
#    history, whose rows between full syncs hold the *predicted* state of inactive particles
#    (not a conserved quantity): measured 1.05e-3 -> 2e-3; the conserved energy is asserted at
#    the outputs (--max-energy-output).
mfm_test(NAME sedov3d.n32 DRIVER ${HYDRO_DRIVERS}/sedov.py DIM 3 TIMEOUT 900
         FIXTURES_SETUP mfm_sedov3d_n32
         CASE_ARGS --max-energy-output 1e-10
         ARGS --dim 3 --n 32 --t-end 0.05 --max-energy 2e-3 --max-radius-error 0.075
              --max-edge-error 0.042 --max-l1-density 0.29 --max-angular-scatter 1.2e-3
              --particle-rtol 0.02)
#    Energy to round-off in every step (numerics.md 8.2, B-exact: < 1e-10), with the safeguards
#    exercised: the u floor (never lose more than half of u in one exchange, numerics.md 4.11)
#    and the dual-energy switch fire in the cold, kinetic-dominated gas that the blast sweeps up
#    (measured 96 and 72 events on np1 and np2); the neighbours of each such particle give back
#    the energy it created (mfm_fluxes.cpp, return_safeguard_energy), so the largest exchange
#    error is 1.3e-13 (it was 9.5e-9 before the return). No return may be capped (a neighbour's
#    own u-half floor), or the energy would not be exact.
mfm_summary_check(NAME sedov3d.n32.energy FIXTURES mfm_sedov3d_n32
                  SUMMARIES ${B}/sedov3d.n32.mfm.json
                  ASSERTS "worst.energy_output<=1e-10" "worst.exchange_error<=1e-10"
                          "runs.np1.counters.u_floor>=1"
                          "runs.np1.counters.energy_returned_by_neighbours>=1"
                          "runs.np1.counters.energy_return_capped<=0"
                          "runs.np2.counters.energy_return_capped<=0")

# 4. Sedov-Taylor 2D, 64^2, t = 0.06 (R_s = 0.2826), with the wake-up and once more without
#    it (WakeUpFactor 0; run "nowake", left out of the energy checks).
#    measured (wake-up): radius_error 0.0355, edge 0.0070, l1 0.146, angular scatter 5.3e-5,
#    penetration 0, energy 5.8e-14 at t_end (history 2.9e-4), particles np1/np2 3.6e-9;
#    limits: measured + 25 % (radius, l1), 0.012 (edge), 1.5e-4 (scatter), 0.01 (penetration).
#    Without the wake-up: scatter 1.24e-4 (x2.3), energy history 0.30 (the predicted states of
#    the particles the shock overruns on their long steps; 548 dual-energy and 644 u-floor
#    events, whose energy the neighbours give back: 6e-14 at t_end), no penetration (MFM's
#    shock stays sharp): asserted ratios >= 2 (scatter) and >= 10 (history energy error).
#    Before the safeguard energy was returned, the floor heated the overrun particles (7.6e-2
#    of E at t_end) and the scatter ratio was 7.6.
mfm_test(NAME sedov2d.wakeup DRIVER ${HYDRO_DRIVERS}/sedov.py DIM 2 TIMEOUT 300
         FIXTURES_SETUP mfm_sedov2d_wakeup
         CASE_ARGS --exclude-run nowake
         ARGS --dim 2 --n 64 --t-end 0.06 --compare-nowake --max-energy 1e-3
              --max-radius-error 0.045 --max-edge-error 0.012 --max-l1-density 0.18
              --max-angular-scatter 1.5e-4 --max-penetration 0.01 --min-scatter-ratio 2
              --min-energy-ratio 10 --particle-rtol 5.6e-3)

# 5. Kelvin-Helmholtz 2D (McNally), 32 per unit length (1547 particles), t = 1.5, 1 rank:
#    growth time 1/sigma over 0.5 <= t <= 1.5 in [0.5, 0.9] (~0.7, numerics.md 8.3; the SPH
#    test's range). M(t) against the SPH n128 table (not converged) is recorded, not asserted.
#    measured: growth time 0.782, M(1.5)/M(0) = 3.62, mixed fraction 0.031; max |M/M_ref - 1|
#    0.67 against the SPH table (MFM grows faster than SPH at 4x the resolution).
mfm_test(NAME kh2d.n32 DRIVER ${HYDRO_DRIVERS}/kh.py DIM 2 TIMEOUT 600
         ARGS --n 32 --t-end 1.5 --fit-window 0.5 1.5 --growth-time-range 0.5 0.9
              --reference ${HYDRO_DRIVERS}/kh_reference_n128.txt --ranks 1)
#    Rank agreement on the same ICs to t = 0.4 (np1, np2). To t = 1.5 the two runs diverge at
#    the particle scale (measured at t = 1.5: particles dx/L 0.07, mixed fraction 17 %, M(t) 1 %,
#    growth time 0.3 %: the grid-scale shear instability amplifies the round-off differences).
#    measured at t = 0.4: figures 4.2e-5, particles 5.4e-5 (limit x 10).
mfm_test(NAME kh2d.n32.ranks DRIVER ${HYDRO_DRIVERS}/kh.py DIM 2 TIMEOUT 300
         FIXTURES_SETUP mfm_kh2d_n32_ranks
         ARGS --n 32 --t-end 0.4 --fit-window 0.0 0.4 --particle-rtol 5.4e-4)

# 6. Sound wave, 1D (numerics.md 5.4 and 8.12): one wavelength in the periodic unit box,
#    gamma 5/3, P0 = 3/5, right-moving, t = 1, N = 32, 64, 128, 256 per wavelength (uniform
#    lattice; soundwave.py and ics/gadfly_ics/soundwave.py say why). Convergence target:
#    fitted slope of log L1(v) vs log N <= -1.8 (second order is -2; -1.8 leaves room for the
#    pre-asymptotic N = 32 and rejects any first-order error, -1 to -1.5). Rank agreement at
#    N = 64 (32, 64 for the binned case): the particles to 1e-8 (uniform: v ~ 1e-4 c) and 1e-6
#    (A = 1e-6: velocities are 1e-6 c, so round-off of c-sized pressure forces is 1e-10 to
#    3e-8 of v_max).
#    a) Uniform medium (rho0 = c0 = 1), A = 1e-4, every particle on one bin, against the
#       exact simple wave (the translated wave + O(A^2)). measured: L1(v)/(cA) 2.56e-2,
#       7.08e-3, 8.10e-4, 1.95e-4, slope -2.42 (rho, P: -2.38); guard on N = 256: + 25 %.
mfm_test(NAME soundwave1d.uniform DRIVER soundwave.py DIM 1 TIMEOUT 300
         ARGS --sizes 32 64 128 256 --amplitude 1e-4 --all-ranks-sizes 64 --max-bins 1
              --max-slope -1.8 --max-l1 2.5e-4 --plot-dir ${B}/img)
#    b) The point of the test: individual time steps. A temperature stratification in pressure
#       equilibrium, sound speed varying smoothly by a factor 4 (rho0 by 16), makes the CFL step
#       dx / c vary by 4 across the box: 3 occupied bins (asserted >= 3), which the wave
#       crosses. The background is an exact equilibrium of the scheme (uniform lattice, equal
#       faces, P* = P0). A = 1e-6; reference: the linearised Euler equations (exact in time,
#       spectral in space). Conservation, round-off energy and rank agreement are asserted
#       here; L1(v) at N = 256 against measured + 25 % (25.7 A: the error does not converge).
mfm_test(NAME soundwave1d.bins DRIVER soundwave.py DIM 1 TIMEOUT 300
         FIXTURES_SETUP mfm_soundwave1d_bins
         ARGS --sizes 32 64 128 256 --amplitude 1e-6 --c-ratio 4 --all-ranks-sizes 32 64
              --min-bins 3 --max-l1 32 --particle-rtol 1e-6 --plot-dir ${B}/img)
#       Second order across bins (numerics.md 5.4): MISSED. measured L1(v)/(cA) 68, 23, 116,
#       26 (slope -0.19): the background itself starts to move at the bin boundaries (max |v|
#       4e-4 c after the first two steps, from rest), an error ~ CourantFac^2 (N = 64: 23, 5.4,
#       1.4 at C = 0.2, 0.1, 0.05) independent of N. With every particle on one bin (c below)
#       the same set-up converges at -1.94. docs/validation.md, "MFM: second order across
#       time bins".
#    Fixed (was a known failure at slope -0.19): MFM now drifts the gas with each particle's own
#    predicted velocity (src/core/step_phases.cpp drift_to). measured after the fix: 0.119,
#    0.0465, 0.0101, 0.00243, slope -1.91, the one-bin control's accuracy.
mfm_summary_check(NAME soundwave1d.bins.order FIXTURES mfm_soundwave1d_bins
                  SUMMARIES ${B}/soundwave1d.bins.json ASSERTS "slope_l1_velocity<=-1.8"
                  LABELS regression)
#    c) Control: the stratified medium of b) with every particle on one bin (MaxSizeTimestep
#       0.05 / N, half the shortest CFL step). measured: 0.118, 0.0449, 0.00950, 0.00226,
#       slope -1.94 (P: -1.80); guard on N = 256: + 25 %.
mfm_test(NAME soundwave1d.onebin DRIVER soundwave.py DIM 1 TIMEOUT 300
         ARGS --sizes 32 64 128 256 --amplitude 1e-6 --c-ratio 4 --max-step-per-n 0.05
              --max-bins 1 --all-ranks-sizes 64 --max-slope -1.8 --max-l1 2.9e-3
              --particle-rtol 1e-6 --tag soundwave1d_c4_onebin --plot-dir ${B}/img)

# 7. Particle-level rank agreement of the shock and shear tests to the SPH tests' 1e-8.
mfm_known_failure(NAME rank_agreement.particles
                  FIXTURES mfm_sod1d_std mfm_sod1d_mach1.5 mfm_sod1d_mach100 mfm_sod3d_std_n16
                           mfm_sod3d_mach100_n16 mfm_sedov3d_n32 mfm_sedov2d_wakeup
                           mfm_kh2d_n32_ranks
                  SUMMARIES ${B}/sod1d.std.mfm.json ${B}/sod1d.mach1.5.mfm.json
                            ${B}/sod1d.mach100.mfm.json ${B}/sod3d.std.n16.mfm.json
                            ${B}/sod3d.mach100.n16.mfm.json ${B}/sedov3d.n32.mfm.json
                            ${B}/sedov2d.wakeup.mfm.json ${B}/kh2d.n32.ranks.mfm.json
                  ASSERTS "worst.particle_diff<=1e-8")

# =======================================================================================
# Slow (label slow): higher resolutions.
# 8. Sod 1D, Mach 1.5 and Mach 100 at N = 450, 900, 1800: the rate and the 1 % plateau.
foreach(m 1.5 100)
  mfm_test(NAME sod1d.mach${m}.n1800 DRIVER ${HYDRO_DRIVERS}/sod.py DIM 1 LABELS slow
           TIMEOUT 1200
           ARGS --dim 1 --sizes 450 900 1800 --mach ${m} --rate-range 0.7 1.15
                --max-plateau-error 0.01 --particle-rtol 1e-3)
endforeach()
# 9. Sod 3D at 32 across (147456 particles): L1(rho) <= 0.030 (the target of the SPH tests,
#    sod3d.std.n32). measured (np1): l1 rho 0.0130 (SPH 0.0279), v 0.0306 (0.0673), P 0.0134
#    (0.0310): first-order convergence from 16 across (SPH: none); limits for v, P: + 15 %.
mfm_test(NAME sod3d.std.n32 DRIVER ${HYDRO_DRIVERS}/sod.py DIM 3 LABELS slow TIMEOUT 7200
         FIXTURES_SETUP mfm_sod3d_std_n32
         ARGS --dim 3 --sizes 32 --max-l1-density 0.030 --max-l1-velocity 0.035
              --max-l1-pressure 0.0155 --rank-rtol 0.05 --rank-atol 0.02 --particle-rtol 1)
#    The MFM issue's target on this set-up: L1(rho) <= 0.012 with MFM-HLLC. Missed: 0.0130 at
#    a0cc347, 0.0135 on the final code (GIZMO general limiter; 0.0128 with MfmEntropicSwitch 0).
#    The contact (x = 1.11-1.15) carries a third of it, the shock a tenth (docs/validation.md).
mfm_known_failure(NAME sod3d.std.n32.target FIXTURES mfm_sod3d_std_n32 LABEL slow
                  SUMMARIES ${B}/sod3d.std.n32.json ASSERTS "sizes.32.l1_density<=0.012")
#    The 3D plateau target (numerics.md 8.1: 3 %), missed at 16 across, is met at 32 across
#    (measured P* 1.3 %, left-star P 2.2 %, u 1.0 %, right-star P 1.0 %).
mfm_summary_check(NAME sod3d.std.n32.plateau FIXTURES mfm_sod3d_std_n32 LABELS slow
                  SUMMARIES ${B}/sod3d.std.n32.json
                  ASSERTS "sizes.32.p_star_error<=0.03" "sizes.32.u_star_error<=0.03"
                          "sizes.32.left_star_p_error<=0.03" "sizes.32.left_star_u_error<=0.03")
#    Contact blip < 5 % and post-shock oscillation < 2 %: still missed at 32 across (measured
#    5.0 %, 3.7 %; 16 across: 10.8 %, 7.3 %).
mfm_known_failure(NAME sod3d.std.n32.contact FIXTURES mfm_sod3d_std_n32 LABEL slow
                  SUMMARIES ${B}/sod3d.std.n32.json
                  ASSERTS "sizes.32.plateau_p_dev<0.05" "sizes.32.plateau_u_dev<0.02")
#    Mach 1.5 at 16 across. measured (np1 / np2): l1 rho 0.0296 / 0.0289 (SPH 0.0244), v 0.0525
#    / 0.0495 (SPH 0.0768), P 0.0288 / 0.0287 (SPH 0.0356); P* 6.4 % (SPH +23 %); + 15 %.
mfm_test(NAME sod3d.mach1.5.n16 DRIVER ${HYDRO_DRIVERS}/sod.py DIM 3 LABELS slow TIMEOUT 1800
         ARGS --dim 3 --sizes 16 --mach 1.5 --max-l1-density 0.034 --max-l1-velocity 0.060
              --max-l1-pressure 0.033 --rank-rtol 0.05 --rank-atol 0.02 --particle-rtol 1)
# 10. Sedov 3D at 64^3 (262144 particles): radius within max(1 H, 0.02 R_s) = H = 0.089 R_s
#     and peak density >= 2.5 (numerics.md 8.2, MFM at 64^3); energy at t_end to round-off
#     (the safeguards' energy is returned by the neighbours, as at 32^3).
#     measured (np1): radius_error 0.0185 (0.21 H), peak density 2.66, l1 0.072, edge 0.016,
#     energy 4.1e-12 / 2.1e-12 (np1 / np2) at t_end, exchange <= 1.3e-12 (768 u-floor and 168
#     dual-energy events, returned; 2.0e-8 before the return), history 3.4e-4; 286 steps.
#     np1 vs np2: figures identical to 4 digits, particles dx/L 6.9e-10, dv/vmax 1.1e-7
#     (before the return: 3.3e-4 and 0.41 -- the created heat amplified round-off); the
#     limits are kept: --rank-rtol 3.3e-3, and rank_agreement.sedov3d.n64 (particles 1e-8)
#     stays a known failure at 1.1e-7.
mfm_test(NAME sedov3d.n64 DRIVER ${HYDRO_DRIVERS}/sedov.py DIM 3 LABELS slow TIMEOUT 7200
         FIXTURES_SETUP mfm_sedov3d_n64
         CASE_ARGS --max-energy-output 1e-10
         ARGS --dim 3 --n 64 --t-end 0.05 --max-energy 1e-3 --max-radius-error 0.089
              --min-peak-density 2.5 --rank-rtol 3.3e-3 --particle-rtol 10)
mfm_summary_check(NAME sedov3d.n64.energy FIXTURES mfm_sedov3d_n64 LABELS slow
                  SUMMARIES ${B}/sedov3d.n64.mfm.json
                  ASSERTS "worst.energy_output<=1e-10" "worst.exchange_error<=1e-10"
                          "runs.np1.counters.energy_return_capped<=0"
                          "runs.np2.counters.energy_return_capped<=0")
mfm_known_failure(NAME rank_agreement.sedov3d.n64 FIXTURES mfm_sedov3d_n64 LABEL slow
                  SUMMARIES ${B}/sedov3d.n64.mfm.json
                  ASSERTS "worst.rank_error_diff<=1e-4" "worst.particle_diff<=1e-8")
# 11. Kelvin-Helmholtz at 64 per unit length (6188 particles), 1 rank: growth time in
#     [0.5, 0.9]; M(t) against the SPH n128 table within 20 % (the SPH kh2d.n64 criterion;
#     the table is an SPH run, not a converged solution).
mfm_test(NAME kh2d.n64 DRIVER ${HYDRO_DRIVERS}/kh.py DIM 2 LABELS slow TIMEOUT 3600
         FIXTURES_SETUP mfm_kh2d_n64
         ARGS --n 64 --t-end 1.5 --fit-window 0.5 1.5 --growth-time-range 0.5 0.9
              --reference ${HYDRO_DRIVERS}/kh_reference_n128.txt --ranks 1 --plot-dir ${B}/img)
mfm_known_failure(NAME kh2d.n64.reference FIXTURES mfm_kh2d_n64 LABEL slow
                  SUMMARIES ${B}/kh2d.n64.json ASSERTS "ref_max_rel<=0.2")
# 12. Sound wave, 3D: the 1D set-ups of 6 along x of a 1 x W x W box (W = 8 / N, 32
#     neighbours), N = 32, 64, 128 (2048 to 8192 particles; at N = 16 the fit is still
#     pre-asymptotic, local slope -1.65, and only 2 bins are occupied in the stratified case),
#     rank agreement at N = 32. MaxNumNgbDeviation 1e-5: with the default tolerance (0.05
#     neighbours of 32) the smoothing lengths of the lattice scatter by 5e-4, a face-closure
#     error of the same relative size, larger than the wave's dP/P0 = 1.7e-4 at A = 1e-4; it
#     excites lattice noise (measured v_y rms 0.035 A, L1(v) 0.063, 0.124, 0.0071 for N = 16,
#     32, 64: not monotone); with 1e-5: 0.048, 0.015, 0.0042 (slope -1.76 over 16-64).
#     measured (N = 32, 64, 128): uniform 0.0154, 0.0042, 0.0011 (slope -1.92); stratified
#     with 3 bins 47, 23, 29 (slope -0.35; default tolerance, before the drift fix of
#     docs/validation.md), on 27914f5: 0.130, 0.0488, 0.0165 (slope -1.49, local -1.42,
#     -1.57: converging, not yet second order; known failure below).
mfm_test(NAME soundwave3d.uniform DRIVER soundwave.py DIM 3 LABELS slow TIMEOUT 3600
         ARGS --dim 3 --sizes 32 64 128 --amplitude 1e-4 --all-ranks-sizes 32 --max-bins 1
              --max-slope -1.8 --param MaxNumNgbDeviation=1e-5 --plot-dir ${B}/img)
mfm_test(NAME soundwave3d.bins DRIVER soundwave.py DIM 3 LABELS slow TIMEOUT 3600
         FIXTURES_SETUP mfm_soundwave3d_bins
         ARGS --dim 3 --sizes 32 64 128 --amplitude 1e-6 --c-ratio 4 --all-ranks-sizes 32
              --min-bins 3 --particle-rtol 1e-6 --param MaxNumNgbDeviation=1e-5
              --plot-dir ${B}/img)
mfm_known_failure(NAME soundwave3d.bins.order FIXTURES mfm_soundwave3d_bins LABEL slow
                  SUMMARIES ${B}/soundwave3d.bins.json ASSERTS "slope_l1_velocity<=-1.8")
