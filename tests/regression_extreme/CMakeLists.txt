# Stability at the extremes (label extreme; docs/extremes.md): MFM on problems at the limits
# of its safeguards -- Mach 1000 shock, near-vacuum, 1e8 energy contrast, Mach 1342 bulk
# flow, Noh implosion, 22 time bins at once.
#
# Every run test runs the MFM executables of the presets mfm-1d, mfm-2d, mfm (cache variables
# below; default build/<preset>/gadfly next to this build) on 1 and 2 ranks and asserts, besides
# its problem's figures (extreme_common.py): no NaN/inf in any snapshot field, rho, P, u > 0
# everywhere, the "MFM totals" safeguard counters parsed and printed (singular matrices and
# zero-velocity retries asserted zero, plus the ones each test names), particle masses
# bitwise, momentum to 1e-12, energy to 1e-12 (the energy of dual-energy and u-floor events is
# given back by the neighbours; only a capped return would fall back to --max-energy). A missing executable makes
# the test "skipped" (exit 77) with the command that builds it.
#
# Labels: extreme (the suite, ~2 min of CPU on 2 cores), slow (heavier variants),
# known-failure (targets the current MFM misses, checked on the summary JSON of a run test
# with tests/regression/check_summaries.py; run with -L known-failure, exclude with
# -LE known-failure). "measured X" = value on this build (x86-64, GCC, Release).
if(NOT COMMAND gadfly_regression)
  message(STATUS "regression_extreme: tests/regression not configured (needs a 3D build), skipped")
  return()
endif()

# gadfly_regression (tests/regression) reads these from the calling directory's scope.
set(GADFLY_MFM1D_EXE ${CMAKE_SOURCE_DIR}/build/mfm-1d/gadfly CACHE FILEPATH "1D MFM gadfly (preset mfm-1d)")
set(GADFLY_MFM2D_EXE ${CMAKE_SOURCE_DIR}/build/mfm-2d/gadfly CACHE FILEPATH "2D MFM gadfly (preset mfm-2d)")
set(GADFLY_MFM3D_EXE ${CMAKE_SOURCE_DIR}/build/mfm/gadfly CACHE FILEPATH "3D MFM gadfly (preset mfm)")
set(EXTREME_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(EXTREME_EXES --mfm-1d ${GADFLY_MFM1D_EXE} --mfm-2d ${GADFLY_MFM2D_EXE} --mfm-3d ${GADFLY_MFM3D_EXE})
set(B ${CMAKE_CURRENT_BINARY_DIR})

# extreme_test(NAME n SCRIPT s [LABELS ...] [TIMEOUT t] [ARGS ...])
function(extreme_test)
  cmake_parse_arguments(X "" "NAME;SCRIPT;TIMEOUT" "LABELS;ARGS" ${ARGN})
  if(NOT X_LABELS)
    set(X_LABELS extreme)
  endif()
  if(NOT X_TIMEOUT)
    set(X_TIMEOUT 300)
  endif()
  set(name extreme.${X_NAME})
  gadfly_regression(NAME ${name} SCRIPT ${X_SCRIPT} DIR ${EXTREME_DIR} NP 2 LABELS ${X_LABELS}
                    TIMEOUT ${X_TIMEOUT} WORKDIR ${B}/${X_NAME}
                    ARGS ${EXTREME_EXES} --summary ${B}/${X_NAME}.json ${X_ARGS})
  string(REPLACE "." "_" fixture ${X_NAME})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_SETUP extreme_${fixture})
endfunction()

# known_failure(NAME n OF run-test LABEL l ASSERTS ...): a target checked on the summary JSON
# of run test OF (no run of its own).
function(extreme_known_failure)
  cmake_parse_arguments(K "FIXED" "NAME;OF;LABEL" "ASSERTS" ${ARGN})
  string(REPLACE "." "_" fixture ${K_OF})
  # FIXED: the target is met now (it was a known failure when the test was written).
  if(K_FIXED)
    set(labels "${K_LABEL}")
  else()
    set(labels "${K_LABEL};known-failure")
  endif()
  gadfly_summary_check(NAME extreme.${K_NAME} SUMMARIES ${B}/${K_OF}.json ASSERTS ${K_ASSERTS}
                       LABELS ${labels} FIXTURES extreme_${fixture})
endfunction()

# ---------------------------------------------------------------------------------------
# 1. Sod tube at shock Mach 1000, 1D (900 particles, gamma 5/3, P_L/P_R = 6.4e6, t = 0.15,
#    MaxSizeTimestep = t_end). Shock within 2 post-shock spacings (5e-3; measured offset
#    8.4e-4), plateau P*, u* within 2 % (measured 1.4e-4, 1.5e-4). The u floor fires 4 times
#    (the cold pre-shock gas hit by the shock), its energy returned: energy 5.9e-16 (2.7e-9
#    before the return).
extreme_test(NAME sod1d_mach1000 SCRIPT sod_mach.py
             ARGS --npart 900 --mach 1000 --max-plateau-error 0.02
                  --expect-zero exact_bad first_order_retries dual_energy)

# 2. Toro test 2 ("123"), 1D, 800 particles in [0, 2], t = 0.15. Measured: min rho 0.0343
#    (exact 0.0219), L1 rho 4.5e-3, v 2.4e-3, P 5.4e-3 -> limits + ~35 %; collision shocks
#    offset 2.2e-4 -> limit 1.2e-3 (2 post-shock spacings); no safeguard changes E (round-off).
#    Mirror asymmetry of u 2.8e-3 -> guard 1e-2 (target: known failure below).
#    Re-measured after the net-exchange fix and the face-frame velocity limiter: mirror
#    asymmetry of u 1.3e-3 -> guard 5e-3 (the bin choice of mirror particles near a
#    power-of-two threshold differs; with one bin it is 1.7e-10).
extreme_test(NAME toro123 SCRIPT toro123.py
             ARGS --npart 800 --max-l1-density 0.006 --max-l1-velocity 0.0032
                  --max-l1-pressure 0.0073 --max-shock-offset 0.0012 --max-asymmetry-u 5e-3
                  --expect-zero exact_bad dual_energy u_floor)
extreme_known_failure(NAME toro123.mirror_symmetry OF toro123 LABEL extreme
                      ASSERTS "runs.1.asymmetry_u<=1e-8" "runs.1.asymmetry_rho<=1e-8")

# 3. Sedov blast, u_inj / u_0 = 1e8, 2D 64^2, t = 0.06, MaxSizeTimestep = t_end. Measured:
#    R_peak within 0.39 H (3.5 %) of R_s, peak density 2.70; no energy-changing safeguard
#    (energy < 1e-15).
extreme_test(NAME sedov2d_contrast1e8 SCRIPT sedov_contrast.py
             ARGS --dim 2 --n 64 --contrast 1e8 --t-end 0.06 --max-radius-error-h 1.0
                  --max-radius-error 0.06 --min-peak-density 2.5 --rank-rtol 1e-4
                  --expect-zero exact_bad dual_energy u_floor)
#    The synchronised state at full syncs between outputs (vel - prepaid_vel, thermal -
#    prepaid_thermal, which becomes u of the next step) should carry the conserved energy:
#    measured 1.6e-4 off (energy.txt rows), docs/extremes.md "Known defects" 3.
# Fixed by booking the prepaid part of each exchange as total energy (src/hydro/mfm).
extreme_known_failure(FIXED NAME sedov2d_contrast1e8.synchronised_energy OF sedov2d_contrast1e8
                      LABEL extreme ASSERTS "runs.1.energy_txt_full_sync<=1e-10")

# 4. Cold bulk flow, 2D 32^2, E_kin/E_th = 1e6 (Mach 1342). Control (MfmDualEnergyEta 0,
#    257 steps): max |u/u0 - 1| measured 1.6e-11, |v - v0|/c0 1.9e-10 -> limits 1e-6.
#    Default (MfmDualEnergyEta 1e-3, t = 1000, ~320 steps): the gas heats to u/u0 = 10.6,
#    energy +9e-6 (bound 1e-4) -- a defect of the dual-energy path (docs/extremes.md): target
#    max |u/u0 - 1| <= 1e-6 is the known failure below.
extreme_test(NAME coldflow2d SCRIPT coldflow.py
             ARGS --dim 2 --n 32 --ratio 1e6 --t-end-control 2000 --t-end-default 1000
                  --max-du 1e-6 --max-dv 1e-6 --max-energy-default 1e-4 --rank-rtol 0.05
                  --expect-zero exact_bad u_floor)
# Fixed by applying the net exchange of each particle once per sync point (the dual-energy
# update no longer adds |dv|^2/2 of heat for every single pair kick).
extreme_known_failure(FIXED NAME coldflow2d.default_heating OF coldflow2d LABEL extreme
                      ASSERTS "runs.default.1.max_du_rel<=1e-6" "runs.default.2.max_du_rel<=1e-6")

# 5. Noh implosion, 2D 80^2 in [0, 2)^2, t = 0.6, MaxSizeTimestep 0.01. Measured: median
#    post-shock rho 15.25 (-4.7 %; target 10 %), shock 1.2 post-shock spacings outside t/3,
#    pre-shock rho +0.3 %, sector scatter 4.8e-5. The dual-energy switch fires in the cold
#    inflow (383,586 events), its energy returned: energy 0 at the outputs, exchange 4.6e-14
#    (9.9e-7 before the return).
extreme_test(NAME noh2d SCRIPT noh.py TIMEOUT 400
             ARGS --dim 2 --n 80 --t-end 0.6 --max-post-density-error 0.10 --max-shock-error 2
                  --max-pre-density-error 0.02 --max-sector-scatter 2e-3
                  --expect-zero exact_bad u_floor)

# 6. Deep time bins, 1D (392 particles: hot core 1e4 times denser than the cold ambient, CFL
#    steps 1e8 apart). Measured: 22 bins occupied at once (39..60, span 21) for 74 sync
#    points, 7386 wake-ups; u floor 4 and dual energy 2 events, returned: energy 0 (4.2e-8
#    before the return).
#    Mirror asymmetry of rho 3.1e-4 -> guard 3e-3 (target: known failure below).
extreme_test(NAME deepbins1d SCRIPT deepbins.py
             ARGS --t-end 0.1 --min-bins 20 --min-span 19 --min-woken 100
                  --max-asymmetry 3e-3 --expect-zero exact_bad)
# Fixed by the order-independent net exchange.
extreme_known_failure(FIXED NAME deepbins1d.mirror_symmetry OF deepbins1d LABEL extreme
                      ASSERTS "runs.1.asymmetry_rho<=1e-8")

# ---------------------------------------------------------------------------------------
# Slow: heavier variants (minutes each).
# 7. Noh 2D at 128^2 (2 ranks; measured: post-shock rho 15.52 (-3.0 %), shock 0.71 post-shock
#    spacings outside t/3, 1009 steps, 112 s; u floor 22 and dual energy 8.8e6 events:
#    energy 1.0e-6 before their energy was returned; the bound 1e-5 now applies only to capped
#    returns) and 3D at 32^3 (spherical, post-shock rho 64; measured
#    51.3, -19.8 % at this coarse resolution -- numerics.md's 10 % is for 64^3 and more --
#    -> limit 25 %; shock 0.014 = 0.9 post-shock spacings outside; 234 steps, 76 s).
extreme_test(NAME noh2d.n128 SCRIPT noh.py LABELS "extreme;slow" TIMEOUT 3600
             ARGS --dim 2 --n 128 --t-end 0.6 --max-energy 1e-5 --ranks 2)
extreme_test(NAME noh3d.n32 SCRIPT noh.py LABELS "extreme;slow" TIMEOUT 3600
             ARGS --dim 3 --n 32 --t-end 0.6 --max-energy 1e-5 --max-post-density-error 0.25
                  --max-shock-error 2 --max-sector-scatter 2e-3 --ranks 2)
# 8. Sedov, contrast 1e8, 3D 32^3, t = 0.05 (2 ranks; measured: R_peak 0.34 H (5.0 %) inside
#    R_s, peak density 2.10 (numerics.md's 2.5 is for 64^3) -> limit 1.9; energy < 1e-15; 19 s).
extreme_test(NAME sedov3d_contrast1e8 SCRIPT sedov_contrast.py LABELS "extreme;slow" TIMEOUT 3600
             ARGS --dim 3 --n 32 --contrast 1e8 --t-end 0.05 --max-radius-error-h 1.0
                  --max-radius-error 0.07 --min-peak-density 1.9 --ranks 2)
