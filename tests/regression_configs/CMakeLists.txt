# Every selectable configuration end to end (labels regression, configs; docs/validation.md,
# "Every configuration end to end"). The switches that the other suites only unit-test or
# time (docs/tradeoff.md) each get one short run of the 1D Sod tube (numerics.md 8.1)
# against the exact Riemann solution:
#
#   test (configs.*)              preset            Riemann  limiter  kernel       SPH switch
#   mfm-1d-exact.sod1d            mfm-1d-exact      EXACT    TVD      WENDLAND_C2  -
#   mfm-1d-hll.sod1d              mfm-1d-hll        HLL      AREPO    WENDLAND_C4  -
#   mfm-1d-nolimiter.sod1d        mfm-1d-nolimiter  HLLC     NONE     WENDLAND_C6  -
#   sph-1d.cullen-dehnen.sod1d    sph-1d            -        -        CUBIC        ViscositySwitch 2
#
# (HLLC, the GIZMO limiters and the cubic spline are the defaults, run by tests/regression_mfm;
# Balsara SPH by tests/regression_hydro.) The runs reuse the drivers of those suites through
# config_case.py, which first checks that the executable's `gadfly --config` is the preset's
# configuration and afterwards that every run's snapshot carries it in /Config (and the
# run-time switch in /Parameters): tests/regression_hydro/sod.py makes the ICs (ics/make_ics.py
# sod --dim 1), runs N = 450 and 900 (400 and 800 particles per unit length on the dense side),
# t = 0.15, each on 1 and on 2 ranks, and measures with scripts/check_sod.py; for MFM it runs
# under tests/regression_mfm/mfm_case.py. Every test asserts:
#   * L1 of rho, v, P (binned, units rho_L, u*, P_L) at N = 900 <= measured + 25 % (the margin
#     of the 1D MFM and SPH Sod tests: a regression guard);
#   * the convergence rate p of the per-particle L1(rho) ~ N^-p over N = 450, 900 in
#     [0.7, 1.15]: first order at discontinuities (numerics.md 8.1), the range of the other 1D
#     Sod tests;
#   * the plateau P* within 1 % (numerics.md 8.1, 1D);
#   * conservation: masses bitwise, momentum |dp| / (M u*) <= 1e-12 (round-off,
#     hydro_common.py), energy max |dE|/E <= 1e-3 over energy.txt (SPH: time-integration
#     accuracy, the SPH Sod tests' bound); MFM in addition |dE|/E <= 1e-10 at the output times
#     and the flux-exchange energy error <= 1e-10 in every step (round-off, mfm_case.py);
#   * np1 vs np2: the error figures agree to 1e-4 relative (hydro_common.RANK_RTOL) and the
#     particles (x, v, rho) to 1e-8 (PARTICLE_RTOL: round-off), except where the MFM's round-off
#     flips a discrete decision (measured guard x 10, as in tests/regression_mfm).
# Measured on x86-64, GCC 12, Release (the builds of scripts/test.sh); the figures are printed
# by `ctest -R configs. -V` and written to <test>.json, <test>.mfm.json. Each test takes 4-7 s
# on 2 cores (~25 s for the four). A missing executable makes its test "skipped" (exit 77) with
# the command that builds it; one of another configuration makes it fail.
if(NOT COMMAND gadfly_regression)
  message(STATUS "regression_configs: tests/regression not configured (needs a 3D build), skipped")
  return()
endif()

set(CONFIGS_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(HYDRO_DRIVERS ${CMAKE_CURRENT_SOURCE_DIR}/../regression_hydro)
set(MFM_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../regression_mfm)
set(GADFLY_MFM1D_EXACT_EXE ${CMAKE_SOURCE_DIR}/build/mfm-1d-exact/gadfly CACHE FILEPATH
    "1D MFM gadfly, exact solver, TVD limiter, Wendland C2 (preset mfm-1d-exact)")
set(GADFLY_MFM1D_HLL_EXE ${CMAKE_SOURCE_DIR}/build/mfm-1d-hll/gadfly CACHE FILEPATH
    "1D MFM gadfly, HLL solver, AREPO limiter, Wendland C4 (preset mfm-1d-hll)")
set(GADFLY_MFM1D_NOLIMITER_EXE ${CMAKE_SOURCE_DIR}/build/mfm-1d-nolimiter/gadfly CACHE FILEPATH
    "1D MFM gadfly, HLLC chain, no limiter, Wendland C6 (preset mfm-1d-nolimiter)")
set(GADFLY_SPH1D_EXE ${CMAKE_SOURCE_DIR}/build/sph-1d/gadfly CACHE FILEPATH "1D SPH gadfly (preset sph-1d)")
set(B ${CMAKE_CURRENT_BINARY_DIR})

# config_test(NAME n PRESET p EXE e [MFM] EXPECT KEY=VALUE... [CONFIG_ARGS ...] [CASE_ARGS ...]
#             [ARGS ...]): test configs.<n>, the 1D Sod driver on executable e of preset p.
# EXPECT: the switches e and its snapshots must carry; CONFIG_ARGS go to config_case.py,
# CASE_ARGS to mfm_case.py (MFM only), ARGS to sod.py.
function(config_test)
  cmake_parse_arguments(C "MFM" "NAME;PRESET;EXE" "EXPECT;CONFIG_ARGS;CASE_ARGS;ARGS" ${ARGN})
  set(expect)
  foreach(e ${C_EXPECT})
    list(APPEND expect --expect ${e})
  endforeach()
  set(sod --exe ${C_EXE} --summary ${B}/${C_NAME}.json --dim 1 --sizes 450 900
          --rate-range 0.7 1.15 --max-plateau-error 0.01 ${C_ARGS})
  if(C_MFM)
    set(driver ${MFM_DIR}/mfm_case.py)
    set(driver_args --driver ${HYDRO_DRIVERS}/sod.py --require ${C_EXE} ${C_PRESET}
                    --mfm-summary ${B}/${C_NAME}.mfm.json ${C_CASE_ARGS}
                    -- ${sod} --param CourantFac=0.2)
  else()
    set(driver ${HYDRO_DRIVERS}/sod.py)
    set(driver_args ${sod})
  endif()
  set(name configs.${C_NAME})
  gadfly_regression(NAME ${name} SCRIPT config_case.py DIR ${CONFIGS_DIR} NP 2
                    LABELS regression configs TIMEOUT 300 WORKDIR ${B}/${C_NAME}
                    ARGS --driver ${driver} --exe ${C_EXE} --preset ${C_PRESET} ${expect}
                         ${C_CONFIG_ARGS} -- ${driver_args})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
endfunction()

# 1. MFM, exact Riemann solver (Toro's iterative solver tried first, the HLLC chain only if it
#    fails), TVD limiter (Hess & Springel cell limiter + minmod face limiter), Wendland C2
#    (DesNumNgb 0 = 5 in 1D); CourantFac 0.2 as every MFM test.
#    measured (N = 900, np1 = np2): l1 rho 0.00603 v 0.0198 P 0.00601, P* 8.6e-4, rate 0.855;
#    energy at outputs 8e-15, exchange 9e-15, momentum 6e-16; particles np1/np2 5e-13 (N = 450:
#    1e-13). The exact solver never fails and no serious safeguard fires (asserted: 0 steps).
config_test(NAME mfm-1d-exact.sod1d PRESET mfm-1d-exact EXE ${GADFLY_MFM1D_EXACT_EXE} MFM
            EXPECT GADFLY_DIM=1 GADFLY_HYDRO=MFM GADFLY_RIEMANN=EXACT GADFLY_LIMITER=TVD
                   GADFLY_KERNEL=WENDLAND_C2
            CASE_ARGS --max-serious-steps 0
            ARGS --max-l1-density 0.0076 --max-l1-velocity 0.025 --max-l1-pressure 0.0076)

# 2. MFM, HLL (tried first, chain on failure), AREPO cell limiter (Springel 2010) + GIZMO
#    pairwise limiter, Wendland C4 (6 neighbours).
#    measured (N = 900): l1 rho 0.00551 v 0.0191 P 0.00561, P* 7.6e-4, rate 0.913; energy at
#    outputs 8e-15, exchange 7e-15; no serious safeguard (asserted: 0 steps). Particles np1/np2:
#    3.4e-13 at N = 900 but 1.2e-5 at N = 450 (a round-off difference flips a discrete
#    decision, tests/regression_mfm/CMakeLists.txt): guard 1.2e-4 (measured x 10).
config_test(NAME mfm-1d-hll.sod1d PRESET mfm-1d-hll EXE ${GADFLY_MFM1D_HLL_EXE} MFM
            EXPECT GADFLY_DIM=1 GADFLY_HYDRO=MFM GADFLY_RIEMANN=HLL GADFLY_LIMITER=AREPO
                   GADFLY_KERNEL=WENDLAND_C4
            CASE_ARGS --max-serious-steps 0
            ARGS --max-l1-density 0.0069 --max-l1-velocity 0.024 --max-l1-pressure 0.0071
                 --particle-rtol 1.2e-4)

# 3. MFM, HLLC chain, no slope limiter (unlimited least-squares reconstruction), Wendland C6
#    (8 neighbours).
#    measured (N = 900): l1 rho 0.00649 v 0.0256 P 0.00706, P* 1.9e-4, rate 0.864; energy at
#    outputs 8e-15, exchange 6e-15; particles np1/np2 3e-13. Without a limiter the face states
#    at the initial discontinuities overshoot: the chain falls back (HLLC(a) -> HLLC(b) -> PVRS
#    -> exact in ~440 pairs, exact bad -> first-order retry in ~1690) in 180 of the 1025 steps,
#    all among the first 493 (t < 0.073 at N = 900); the same 180 step numbers at N = 450, 900,
#    1800 (the tube has no length scale: step k is the same discrete flow at every N); guard
#    225 (+ 25 %). No failure, no zero-velocity retry, no dual-energy or u-floor event.
config_test(NAME mfm-1d-nolimiter.sod1d PRESET mfm-1d-nolimiter EXE ${GADFLY_MFM1D_NOLIMITER_EXE}
            MFM
            EXPECT GADFLY_DIM=1 GADFLY_HYDRO=MFM GADFLY_RIEMANN=HLLC GADFLY_LIMITER=NONE
                   GADFLY_KERNEL=WENDLAND_C6
            CASE_ARGS --max-serious-steps 225
            ARGS --max-l1-density 0.0082 --max-l1-velocity 0.032 --max-l1-pressure 0.0089)

# 4. SPH with the Cullen & Dehnen (2010) viscosity switch: the sph-1d build (cubic spline,
#    DesNumNgb 0 = 4) with ViscositySwitch 2 (run time; defaults ViscosityAlphaMin 0.05,
#    ViscosityAlphaMax 2, ViscosityDecayLength 0.05), SPH's CourantFac default.
#    measured (N = 900): l1 rho 0.00478 v 0.0139 P 0.00397 (Balsara: 0.00479, 0.0161, 0.00407),
#    P* 4e-5, rate 0.924; energy 5.3e-5 (bound 1e-3), momentum 2e-16; particles np1/np2 3e-12.
#    The switch itself (config_case.py --cd-alpha): alpha >= ViscosityAlphaMin everywhere;
#    on the undisturbed plateau alpha = ViscosityAlphaMin exactly (measured; bound 1.01 x, a
#    Balsara or constant-alpha run has alpha = 1 there); at the shock max alpha 0.525-0.527
#    at N = 450, 900, 1800 (resolution independent), bound 0.26 (half of it: the switch fires).
config_test(NAME sph-1d.cullen-dehnen.sod1d PRESET sph-1d EXE ${GADFLY_SPH1D_EXE}
            EXPECT GADFLY_DIM=1 GADFLY_HYDRO=SPH GADFLY_KERNEL=CUBIC
            CONFIG_ARGS --expect-param ViscositySwitch=2 --cd-alpha 0.26 1.01
            ARGS --param ViscositySwitch=2 --max-l1-density 0.0060 --max-l1-velocity 0.0174
                 --max-l1-pressure 0.0050)
