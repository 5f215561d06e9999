# Regression tests: ctest runs the real gadfly executable on small problems (ICs made by ics/)
# and a Python checker asserts the result (DESIGN.md 12). Every run writes below
# ${CMAKE_CURRENT_BINARY_DIR}/<test>, never into the source tree. The drivers get the MPI
# launcher and its flags as arguments and print the figures they measure (ctest -V shows them).
#
# Labels: regression (runs), regression;errors (bad input), formats (tests/formats).
if(NOT Python3_EXECUTABLE)
  message(STATUS "regression tests: no Python 3 interpreter, not registered")
  return()
endif()
if(NOT GADFLY_DIM EQUAL 3)
  # The ICs and the analytic figures below are 3D.
  message(STATUS "regression tests: GADFLY_DIM=${GADFLY_DIM}, registered only for 3D builds")
  return()
endif()


# gadfly_regression(NAME name SCRIPT file.py [NP n] [LABELS ...] [WORKDIR dir] [ARGS ...]
#                   [FIXTURES_SETUP ...] [FIXTURES_REQUIRED ...] [TIMEOUT s] [DIR d] [EXE path])
# EXE: the executable given as --gadfly (default: this build's gadfly).
function(gadfly_regression)
  cmake_parse_arguments(R "" "NAME;SCRIPT;NP;WORKDIR;TIMEOUT;DIR;EXE"
                        "LABELS;ARGS;FIXTURES_SETUP;FIXTURES_REQUIRED" ${ARGN})
  if(NOT R_EXE)
    set(R_EXE $<TARGET_FILE:gadfly>)
  endif()
  if(NOT R_NP)
    set(R_NP 1)
  endif()
  if(NOT R_LABELS)
    set(R_LABELS regression)
  endif()
  if(NOT R_WORKDIR)
    set(R_WORKDIR ${CMAKE_CURRENT_BINARY_DIR}/${R_NAME})
  endif()
  if(NOT R_TIMEOUT)
    set(R_TIMEOUT 300)
  endif()
  if(NOT R_DIR)
    set(R_DIR ${GADFLY_REG_DIR})
  endif()
  add_test(NAME ${R_NAME}
           COMMAND ${Python3_EXECUTABLE} ${R_DIR}/${R_SCRIPT}
                   --gadfly ${R_EXE}
                   --mpiexec "${GADFLY_REG_MPIEXEC}"
                   "--mpiexec-flags=${GADFLY_REG_MPIEXEC_FLAGS}"
                   --source-dir ${CMAKE_SOURCE_DIR}
                   --workdir ${R_WORKDIR}
                   ${R_ARGS}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${R_NAME} PROPERTIES
    LABELS "${R_LABELS}" PROCESSORS ${R_NP} TIMEOUT ${R_TIMEOUT}
    ENVIRONMENT "${GADFLY_MPI_ENV};PYTHONPATH=${GADFLY_REG_DIR}:${CMAKE_SOURCE_DIR}/scripts:${CMAKE_SOURCE_DIR}/ics;PYTHONDONTWRITEBYTECODE=1")
  if(R_FIXTURES_SETUP)
    set_tests_properties(${R_NAME} PROPERTIES FIXTURES_SETUP "${R_FIXTURES_SETUP}")
  endif()
  if(R_FIXTURES_REQUIRED)
    set_tests_properties(${R_NAME} PROPERTIES FIXTURES_REQUIRED "${R_FIXTURES_REQUIRED}")
  endif()
endfunction()

# gadfly_summary_check(NAME name SUMMARIES json... ASSERTS ... LABELS ... FIXTURES ...): a target
# asserted on the summary JSON of finished run tests (check_summaries.py: every assertion in
# every file), no run of its own; FIXTURES are the run tests' FIXTURES_SETUP names. With the
# label known-failure the target is one the code misses today: see check_summaries.py.
function(gadfly_summary_check)
  cmake_parse_arguments(S "" "NAME" "SUMMARIES;ASSERTS;LABELS;FIXTURES" ${ARGN})
  set(args)
  foreach(a ${S_ASSERTS})
    list(APPEND args --assert ${a})
  endforeach()
  # A known failure passes while its target is missed, fails when it is met ("NOW PASSES") and
  # fails when its run crashed or lost a figure (check_summaries.py --known-failure).
  if("known-failure" IN_LIST S_LABELS)
    list(APPEND args --known-failure)
  endif()
  add_test(NAME ${S_NAME}
           COMMAND ${Python3_EXECUTABLE} ${GADFLY_REG_DIR}/check_summaries.py ${S_SUMMARIES} ${args})
  set_tests_properties(${S_NAME} PROPERTIES LABELS "${S_LABELS}" FIXTURES_REQUIRED "${S_FIXTURES}")
endfunction()

# 1. Density of a 16^3 cubic lattice (rho = 1) on 1, 2 and 3 ranks. The tolerances are those
#    of the cubic spline M4: the other kernels have other lattice errors.
if(GADFLY_KERNEL STREQUAL "CUBIC")
  foreach(np 1 2 3)
    gadfly_regression(NAME regression.lattice_density.np${np} SCRIPT lattice_density.py
                      NP ${np} ARGS --np ${np})
  endforeach()
endif()

# 2. Rank independence of Density and SmoothingLength: ICs, runs on 1/2/3 ranks, comparison,
#    chained with fixtures (the comparison runs after the three runs, the runs after the ICs).
foreach(ics plummer lattice)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/regression.rank_independence.${ics})
  gadfly_regression(NAME regression.rank_independence.${ics}.ics SCRIPT rank_independence.py
                    WORKDIR ${dir} ARGS ics --ics ${ics}
                    FIXTURES_SETUP rankindep_${ics}_ics)
  set(runs)
  foreach(np 1 2 3)
    gadfly_regression(NAME regression.rank_independence.${ics}.np${np} SCRIPT rank_independence.py
                      NP ${np} WORKDIR ${dir} ARGS run --ics ${ics} --np ${np}
                      FIXTURES_REQUIRED rankindep_${ics}_ics
                      FIXTURES_SETUP rankindep_${ics}_np${np})
    list(APPEND runs rankindep_${ics}_np${np})
  endforeach()
  gadfly_regression(NAME regression.rank_independence.${ics}.compare SCRIPT rank_independence.py
                    WORKDIR ${dir} ARGS compare --ics ${ics}
                    FIXTURES_REQUIRED rankindep_${ics}_ics ${runs})
endforeach()

# 3. Ballistic drift in a periodic 2 x 1 x 0.5 box, on 1 and 3 ranks (one driver).
gadfly_regression(NAME regression.ballistic_drift SCRIPT ballistic_drift.py NP 3)
gadfly_regression(NAME regression.gravity.plummer SCRIPT plummer_gravity.py NP 2 TIMEOUT 3600)
gadfly_regression(NAME regression.gravity.tree_update SCRIPT tree_update.py NP 2 TIMEOUT 900)
# Periodic self-gravity (tree + Ewald, numerics.md 6.3): a plane wave's Jeans growth in a static
# periodic cube against cosh(omega t). The default suite runs it on 2 ranks (~80 s on 2 cores:
# the relative criterion opens nearly every node of a uniform medium); 1 against 2 ranks is on
# request (slow, ~5 min), since the Ewald sum's rank independence is unit-tested (test_ewald on
# 1-3 ranks) and the TreePM run below compares 1 and 2 ranks end to end.
gadfly_regression(NAME regression.gravity.periodic_plane_wave SCRIPT periodic_plane_wave.py NP 2
                  TIMEOUT 1800 ARGS --np 2)
gadfly_regression(NAME regression.gravity.periodic_plane_wave.ranks SCRIPT periodic_plane_wave.py
                  NP 2 TIMEOUT 3600 LABELS "regression;slow")
gadfly_regression(NAME regression.gravity.periodic_plane_wave.treepm
                  SCRIPT periodic_plane_wave.py NP 2 TIMEOUT 900 ARGS --pmgrid 64)
# Comoving integration (numerics.md 7, 8.10): the dark-matter Zel'dovich pancake before its
# caustic, TreePM, 1 and 2 ranks (~30 s).
gadfly_regression(NAME regression.cosmology.zeldovich_dm SCRIPT zeldovich.py NP 2 TIMEOUT 900)
# Comoving gas (numerics.md 7.3-7.4, 8.10), SPH and MFM: the static limit against the physical
# scheme at a = 0.5 and a uniform gas's adiabatic expansion (~10 s; 1 and 2 ranks); the gas
# pancake before its caustic with the entropy switch, 2 ranks (~25 s); an LCDM box of gas and
# dark matter to z = 4 (2 x 16^3, Layzer-Irvine, adiabatic gas, P_gas / P_dm; ~15 s); the pancake
# after its caustic, at z = 0, 32^3, against an independent 1D solution (slow).
foreach(scheme sph mfm)
  set(exe $<TARGET_FILE:gadfly>)
  if(scheme STREQUAL "mfm")
    set(exe ${CMAKE_SOURCE_DIR}/build/mfm/gadfly)
  endif()
  gadfly_regression(NAME regression.cosmology.comoving_gas.${scheme} SCRIPT comoving_gas.py NP 2
                    TIMEOUT 600 EXE ${exe})
  gadfly_regression(NAME regression.cosmology.zeldovich_gas.${scheme} SCRIPT zeldovich.py NP 2
                    TIMEOUT 900 EXE ${exe} ARGS --gas --np 2)
  gadfly_regression(NAME regression.cosmology.lcdm_gas.${scheme} SCRIPT lcdm_gas.py NP 2
                    TIMEOUT 1500 EXE ${exe} ARGS --np 2)
  gadfly_regression(NAME regression.cosmology.zeldovich_post.${scheme} SCRIPT zeldovich_post.py
                    NP 2 TIMEOUT 14400 EXE ${exe} LABELS "regression;slow")
endforeach()
# TreePM's own PM step: fewer mesh computations than steps, MaxRMSDisplacementFac acts (~70 s).
gadfly_regression(NAME regression.gravity.pm_step SCRIPT pm_step.py NP 2 TIMEOUT 900)
# Linear growth of a 32^3 dark-matter box from z = 49 to 1 against D(a)^2 (~3 min on 2 cores).
gadfly_regression(NAME regression.cosmology.linear_growth SCRIPT linear_growth.py NP 2
                  TIMEOUT 2400)
foreach(np 1 2)
  gadfly_regression(NAME regression.gravity.free_fall.dm.np${np} SCRIPT free_fall.py NP ${np}
                    TIMEOUT 900 ARGS --case dm --np ${np})
endforeach()
# Gas: the adiabatic compression (u within 10 %) and, for SPH, the late radii are missed today
# (the cold gas shock-heats on its own noise, free_fall.py): known failures on the summaries.
foreach(scheme sph mfm)
  set(exe $<TARGET_FILE:gadfly>)
  if(scheme STREQUAL "mfm")
    set(exe ${CMAKE_SOURCE_DIR}/build/mfm/gadfly)
  endif()
  set(summary ${CMAKE_CURRENT_BINARY_DIR}/free_fall_${scheme}.json)
  gadfly_regression(NAME regression.gravity.free_fall.${scheme} SCRIPT free_fall.py NP 2
                    TIMEOUT 900 EXE ${exe} ARGS --case ${scheme} --np 2 --summary ${summary}
                    FIXTURES_SETUP free_fall_${scheme})
  if(scheme STREQUAL "mfm")  # SPH on 1 rank: free_fall.sph.reconstructed.np1 below
    gadfly_regression(NAME regression.gravity.free_fall.${scheme}.np1 SCRIPT free_fall.py
                      TIMEOUT 900 EXE ${exe} ARGS --case ${scheme} --np 1)
  endif()
  gadfly_summary_check(NAME regression.gravity.free_fall.${scheme}.adiabatic SUMMARIES ${summary}
                       ASSERTS "u_ratio_dev<=0.1" "radius_dev_late<=1"
                       LABELS "regression;known-failure" FIXTURES free_fall_${scheme})
endforeach()
# MFM with GIZMO's particle-level entropy switch and adaptive gas softening: u asserted within
# 10 % of the adiabat up to 0.8 t_ff (measured 1.001, 1.010, 1.046 at 0.3, 0.6, 0.8 t_ff); at
# 0.9 t_ff resolution-scale clumps shock (1.4-1.6): a known failure on the summary.
set(summary ${CMAKE_CURRENT_BINARY_DIR}/free_fall_mfm_switch.json)
gadfly_regression(NAME regression.gravity.free_fall.mfm.entropy_switch SCRIPT free_fall.py NP 2
                  TIMEOUT 900 EXE ${CMAKE_SOURCE_DIR}/build/mfm/gadfly
                  ARGS --case mfm --np 2 --entropy-switch --adaptive-softening
                       --u-asserted-until 0.8 --summary ${summary}
                  FIXTURES_SETUP free_fall_mfm_switch)
gadfly_summary_check(NAME regression.gravity.free_fall.mfm.entropy_switch.radii
                     SUMMARIES ${summary} ASSERTS "radius_dev_late<=1"
                     LABELS "regression" FIXTURES free_fall_mfm_switch)
gadfly_summary_check(NAME regression.gravity.free_fall.mfm.entropy_switch.adiabatic_09
                     SUMMARIES ${summary} ASSERTS "u_ratio_dev<=0.1"
                     LABELS "regression;known-failure" FIXTURES free_fall_mfm_switch)
# SPH with the same and its viscosity on the reconstructed velocity jump (ViscosityReconstruction
# 1): every target met, u within 10 % up to 0.9 t_ff (1.001, 1.006, 1.025, 1.093), on 1 and 2
# ranks.
foreach(np 1 2)
  gadfly_regression(NAME regression.gravity.free_fall.sph.reconstructed.np${np} SCRIPT free_fall.py
                    NP ${np} TIMEOUT 900
                    ARGS --case sph --np ${np} --entropy-switch --adaptive-softening
                         --viscosity-reconstruction --u-asserted-until 0.9)
endforeach()
# Evrard collapse: 3e4 particles to t = 0.8 (profiles) in the default suite, 1e5 to t = 3
# (energy through the bounce) and adaptive gas softening on request.
foreach(scheme sph mfm)
  set(exe $<TARGET_FILE:gadfly>)
  set(extra)
  if(scheme STREQUAL "mfm")
    set(exe ${CMAKE_SOURCE_DIR}/build/mfm/gadfly)
  endif()
  set(summary ${CMAKE_CURRENT_BINARY_DIR}/evrard_${scheme}.json)
  gadfly_regression(NAME regression.gravity.evrard.${scheme} SCRIPT evrard.py NP 2 TIMEOUT 3600
                    EXE ${exe} ARGS --np 2 --summary ${summary} ${extra}
                    FIXTURES_SETUP evrard_${scheme})
  gadfly_regression(NAME regression.gravity.evrard.${scheme}.n1e5 SCRIPT evrard.py NP 2
                    LABELS slow TIMEOUT 14400 EXE ${exe}
                    ARGS --np 2 --npart 100000 --t-end 3 --run-timeout 14000 ${extra})
  # The same with adaptive gas softening (AdaptiveGasSoftening 1, Price & Monaghan 2007), on
  # request (slow: ~5 min each on 2 cores).
  gadfly_regression(NAME regression.gravity.evrard.${scheme}.adaptive SCRIPT evrard.py NP 2
                    LABELS slow TIMEOUT 3600 EXE ${exe}
                    ARGS --np 2 --adaptive-softening ${extra})
endforeach()
# GADGET-4 reaches 0.2 % to t = 3 with 7,208 particles; MFM here 2.7e-4 and SPH 1.3e-4 by t = 0.8.
gadfly_summary_check(NAME regression.gravity.evrard.mfm.energy
                     SUMMARIES ${CMAKE_CURRENT_BINARY_DIR}/evrard_mfm.json
                     ASSERTS "energy_rel<=0.002"
                     LABELS "regression" FIXTURES evrard_mfm)
# Gas sphere in hydrostatic equilibrium in a static NFW halo (numerics.md 8.9), 2e4 particles
# truncated at 2 r_200 and checked inside 0.8 r_200 (the edge expands into vacuum from the start),
# 5 central sound-crossing times; on request (slow: ~2-4 min each on 2 cores). MFM misses the 5 %
# entropy target today (density 4.9 %, entropy 7.7 %): a known failure on its summary.
foreach(scheme sph mfm)
  set(exe $<TARGET_FILE:gadfly>)
  set(extra)
  if(scheme STREQUAL "mfm")
    set(exe ${CMAKE_SOURCE_DIR}/build/mfm/gadfly)
    set(extra --profiles-known-failure)
  endif()
  set(summary ${CMAKE_CURRENT_BINARY_DIR}/nfw_${scheme}.json)
  gadfly_regression(NAME regression.gravity.nfw_static.${scheme} SCRIPT nfw_hydrostatic.py NP 2
                    LABELS slow TIMEOUT 3600 EXE ${exe}
                    ARGS --case ${scheme} --np 2 --r-max 2 --r-out 0.4 --summary ${summary}
                         ${extra}
                    FIXTURES_SETUP nfw_${scheme})
endforeach()
# MfmEntropicSwitch 2 (the adiabatic energy flux on every sub-sonic face) meets the targets that
# GIZMO's switch misses (its hot-to-cold Riemann exchange conducts heat out of the temperature
# maximum): static halo, and the live halo with adaptive softening.
gadfly_regression(NAME regression.gravity.nfw_static.mfm.adiabatic_faces SCRIPT nfw_hydrostatic.py
                  NP 2 LABELS slow TIMEOUT 3600 EXE ${CMAKE_SOURCE_DIR}/build/mfm/gadfly
                  ARGS --case mfm --np 2 --r-max 2 --r-out 0.4 --param MfmEntropicSwitch=2)
gadfly_summary_check(NAME regression.gravity.nfw_static.mfm.profiles
                     SUMMARIES ${CMAKE_CURRENT_BINARY_DIR}/nfw_mfm.json
                     ASSERTS "rho_dev<=0.05" "K_dev<=0.05"
                     LABELS "slow;known-failure" FIXTURES nfw_mfm)
# Live NFW halo (make_ics.py nfw-live: Eddington f(E), exponential cut-off beyond r_200) with the
# gas sphere of nfw_static, SelfGravityOn 1, no external potential (numerics.md 8.9): 2e4 gas +
# 2e4 DM, 5 t_sc; the DM halo alone for 5 t_dyn(r_s); with adaptive gas softening; on request
# (slow: ~5-15 min each on 2 cores).
gadfly_regression(NAME regression.gravity.nfw_live.dm SCRIPT nfw_hydrostatic.py NP 2
                  LABELS slow TIMEOUT 1800 ARGS --live --dm-only --np 2)
foreach(scheme sph mfm)
  set(exe $<TARGET_FILE:gadfly>)
  if(scheme STREQUAL "mfm")
    set(exe ${CMAKE_SOURCE_DIR}/build/mfm/gadfly)
  endif()
  gadfly_regression(NAME regression.gravity.nfw_live.${scheme} SCRIPT nfw_hydrostatic.py NP 2
                    LABELS slow TIMEOUT 3600 EXE ${exe}
                    ARGS --case ${scheme} --np 2 --live --r-max 2 --r-out 0.4
                         --summary ${CMAKE_CURRENT_BINARY_DIR}/nfw_live_${scheme}.json)
  set(extra)
  if(scheme STREQUAL "mfm")
    set(extra --profiles-known-failure)
  endif()
  gadfly_regression(NAME regression.gravity.nfw_live.${scheme}.adaptive SCRIPT nfw_hydrostatic.py
                    NP 2 LABELS slow TIMEOUT 3600 EXE ${exe}
                    ARGS --case ${scheme} --np 2 --live --adaptive-softening --r-max 2 --r-out 0.4
                         --summary ${CMAKE_CURRENT_BINARY_DIR}/nfw_live_${scheme}_adaptive.json
                         ${extra}
                    FIXTURES_SETUP nfw_live_${scheme}_adaptive)
endforeach()
gadfly_regression(NAME regression.gravity.nfw_live.mfm.adaptive.adiabatic_faces
                  SCRIPT nfw_hydrostatic.py NP 2 LABELS slow TIMEOUT 3600
                  EXE ${CMAKE_SOURCE_DIR}/build/mfm/gadfly
                  ARGS --case mfm --np 2 --live --adaptive-softening --r-max 2 --r-out 0.4
                       --param MfmEntropicSwitch=2)
# MFM with adaptive gas softening misses the entropy target (6.0 % at r = 0.21; without it 4.9 %).
gadfly_summary_check(NAME regression.gravity.nfw_live.mfm.adaptive.profiles
                     SUMMARIES ${CMAKE_CURRENT_BINARY_DIR}/nfw_live_mfm_adaptive.json
                     ASSERTS "rho_dev<=0.05" "K_dev<=0.05"
                     LABELS "slow;known-failure" FIXTURES nfw_live_mfm_adaptive)
# Rayleigh-Taylor in a constant field with frozen walls (numerics.md 8.7), 2D builds: 64 x 128 for
# MFM and SPH and the 128 x 256 MFM run with the 5 % convergence of the bubble tip at t = 2; on
# request (slow: ~2-5 min each at 64 x 128, ~15 min at 128 x 256 on 2 cores).
foreach(scheme mfm sph)
  gadfly_regression(NAME regression.gravity.rayleigh_taylor.${scheme} SCRIPT rayleigh_taylor.py
                    NP 2 LABELS slow TIMEOUT 3600 EXE ${CMAKE_SOURCE_DIR}/build/${scheme}-2d/gadfly
                    ARGS --np 2 --summary ${CMAKE_CURRENT_BINARY_DIR}/rt_${scheme}_64.json
                    FIXTURES_SETUP rt_${scheme}_64)
endforeach()
gadfly_regression(NAME regression.gravity.rayleigh_taylor.mfm.128 SCRIPT rayleigh_taylor.py NP 2
                  LABELS slow TIMEOUT 14400 EXE ${CMAKE_SOURCE_DIR}/build/mfm-2d/gadfly
                  ARGS --np 2 --nx 128 --ny 256
                       --summary ${CMAKE_CURRENT_BINARY_DIR}/rt_mfm_128.json
                  FIXTURES_SETUP rt_mfm_128)
gadfly_regression(NAME regression.gravity.rayleigh_taylor.convergence SCRIPT rayleigh_taylor.py
                  LABELS slow
                  ARGS --compare ${CMAKE_CURRENT_BINARY_DIR}/rt_mfm_64.json
                       ${CMAKE_CURRENT_BINARY_DIR}/rt_mfm_128.json
                  FIXTURES_REQUIRED "rt_mfm_64;rt_mfm_128")
gadfly_regression(NAME regression.gravity.external.orbits SCRIPT gravity_external.py
                  ARGS --case orbits)
gadfly_regression(NAME regression.gravity.external.frozen SCRIPT gravity_external.py NP 2
                  ARGS --case frozen)
gadfly_regression(NAME regression.gravity.external.uniform_mfm SCRIPT gravity_external.py NP 2
                  EXE ${CMAKE_SOURCE_DIR}/build/mfm/gadfly ARGS --case uniform_mfm)

# 4. TimeMax = TimeBegin with gas: exactly one snapshot, exit 0 (2 ranks).
gadfly_regression(NAME regression.single_snapshot SCRIPT single_snapshot.py NP 2 ARGS --np 2)

# 5. Bad input on 2 ranks: one table-driven pytest file, split by group so ctest -j can overlap.
foreach(group params ics cmdline)
  gadfly_regression(NAME regression.errors.${group} SCRIPT run_errors.py NP 2
                    LABELS "regression;errors" ARGS --group ${group})
endforeach()

# Sanitizers: bad input (the parameter, IC and command-line cases) and restart continuation
# (SPH Evrard with gravity, 1 and 2 ranks) run by the debug preset's executable (AddressSanitizer
# + UBSan, build/debug; about 1 min each).
if(NOT GADFLY_SANITIZE)
  foreach(group params ics cmdline)
    gadfly_regression(NAME regression.sanitize.errors.${group} SCRIPT run_errors.py NP 2
                      EXE ${GADFLY_DEBUG_DIR}/gadfly LABELS "regression;sanitize;errors"
                      TIMEOUT 900 ARGS --group ${group})
  endforeach()
  foreach(np 1 2)
    gadfly_regression(NAME regression.sanitize.restart.evrard_sph.np${np} SCRIPT restart.py
                      NP ${np} EXE ${GADFLY_DEBUG_DIR}/gadfly LABELS "regression;sanitize"
                      TIMEOUT 900 ARGS --setup evrard_sph --np ${np})
  endforeach()
endif()

# 6. Run-control and thermal parameters act (InitGasTemp, MinEgySpec/MinGasTemp, MaxMemSize,
#    ActivePartFracForNewDomainDecomp; TimeLimitCPU in the restart tests below). The 1D cases use the mfm-1d executable
#    (scripts/test.sh builds it): MFM conserves energy to round-off, which the checks rely on.
set(GADFLY_RUNCONTROL_MFM1D ${CMAKE_SOURCE_DIR}/build/mfm-1d/gadfly)
gadfly_regression(NAME regression.run_control.floor_sph SCRIPT run_control.py NP 2
                  EXE ${CMAKE_SOURCE_DIR}/build/sph-1d/gadfly ARGS --case floor_sph)
foreach(case initgastemp maxmem)
  gadfly_regression(NAME regression.run_control.${case} SCRIPT run_control.py NP 2
                    ARGS --case ${case})
endforeach()
foreach(case floor activefrac)
  gadfly_regression(NAME regression.run_control.${case} SCRIPT run_control.py NP 2
                    EXE ${GADFLY_RUNCONTROL_MFM1D} ARGS --case ${case})
endforeach()

# Threads within a rank (issue 14), tests/regression/threads.py: OMP_NUM_THREADS 2 and 3 give
# the one-thread run's snapshots and logs bit for bit (MFM Sedov with wake-ups, SPH Evrard with
# self-gravity, 1 and 2 ranks; ~10 s each).
foreach(np 1 2)
  gadfly_regression(NAME regression.threads.sedov_mfm.np${np} SCRIPT threads.py NP 2
                    EXE ${CMAKE_SOURCE_DIR}/build/mfm/gadfly ARGS --setup sedov_mfm --np ${np})
  gadfly_regression(NAME regression.threads.evrard_sph.np${np} SCRIPT threads.py NP 2
                    ARGS --setup evrard_sph --np ${np})
endforeach()

# Restart files (issue 13), tests/regression/restart.py: bitwise continuation from a stop file
# and from a restart file, on 1 and 2 ranks, for an MFM Sedov blast with wake-ups, an SPH Evrard
# collapse on a kept gravity tree and the comoving 2 x 16^3 TreePM box (~4, 4 and 50 s);
# TimeLimitCPU (3 s in the default suite, 30 s slow); kill -9 at 20 points (~15 s).
# (Sedov uses build/mfm, which scripts/test.sh builds.)
set(GADFLY_MFM3D ${CMAKE_SOURCE_DIR}/build/mfm/gadfly)
foreach(np 1 2)
  gadfly_regression(NAME regression.restart.sedov_mfm.np${np} SCRIPT restart.py NP ${np}
                    EXE ${GADFLY_MFM3D} ARGS --setup sedov_mfm --np ${np})
  gadfly_regression(NAME regression.restart.evrard_sph.np${np} SCRIPT restart.py NP ${np}
                    ARGS --setup evrard_sph --np ${np})
  gadfly_regression(NAME regression.restart.lcdm_treepm.np${np} SCRIPT restart.py NP ${np}
                    TIMEOUT 900 ARGS --setup lcdm_treepm --np ${np})
endforeach()
# Another rank count on resuming: 2 -> 3 and 3 -> 1, within 10x the rank-count spread (~4 s).
gadfly_regression(NAME regression.restart.ranks.sedov_mfm SCRIPT restart.py NP 3
                  EXE ${GADFLY_MFM3D} ARGS --case ranks --setup sedov_mfm --np 2 --np-resume 3)
gadfly_regression(NAME regression.restart.ranks.evrard_sph SCRIPT restart.py NP 3
                  ARGS --case ranks --setup evrard_sph --np 3 --np-resume 1)
gadfly_regression(NAME regression.restart.ranks.lcdm_treepm SCRIPT restart.py NP 3 TIMEOUT 900
                  LABELS "regression;slow"
                  ARGS --case ranks --setup lcdm_treepm --np 2 --np-resume 3)
# RestartFlag 2 N: from a snapshot in the middle of the run (~2 s).
gadfly_regression(NAME regression.restart.snapshot.sedov_mfm SCRIPT restart.py NP 2
                  EXE ${GADFLY_MFM3D} ARGS --case snapshot --setup sedov_mfm)
gadfly_regression(NAME regression.restart.snapshot.evrard_sph SCRIPT restart.py NP 2
                  ARGS --case snapshot --setup evrard_sph)
gadfly_regression(NAME regression.restart.timelimit SCRIPT restart.py NP 2 EXE ${GADFLY_MFM3D}
                  ARGS --case timelimit --setup sedov_mfm --sedov-n 32 --limit 3)
gadfly_regression(NAME regression.restart.timelimit30 SCRIPT restart.py NP 2 EXE ${GADFLY_MFM3D}
                  TIMEOUT 900 LABELS "regression;slow"
                  ARGS --case timelimit --setup sedov_mfm --sedov-n 56 --limit 30)
gadfly_regression(NAME regression.restart.kill SCRIPT restart.py NP 2 EXE ${GADFLY_MFM3D}
                  TIMEOUT 600 ARGS --case kill --setup sedov_mfm --sedov-n 24 --kills 20)

# 7. Snapshot formats (yt, pynbody, h5py profile, multi-file, output list): tests/formats.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../formats/CMakeLists.txt)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../formats ${CMAKE_CURRENT_BINARY_DIR}/../formats)
endif()

# 8. GADGET legacy binary ICs (ICFormat 1 and 2, gadfly_ics.gadget_binary) start the same run as
#    HDF5 ICs: identical snapshots at TimeBegin (2 ranks).
gadfly_regression(NAME regression.ics.binary_formats SCRIPT binary_ics.py NP 2 ARGS --np 2)
