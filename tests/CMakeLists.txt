# ctest suite. Unit tests: one executable per tests/unit/test_*.cpp, each run on 1, 2 and 3 ranks
# (labels unit, mpi). Regression and format tests are registered in their own folders.
set(GADFLY_MPIEXEC ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG})
# Open MPI refuses to run as root and to oversubscribe 2 cores with 3 ranks without these flags.
# --bind-to none: Open MPI binds the ranks of a job that fits the slots to cores counted from
# core 0, so two 1-rank tests run by ctest -j2 shared core 0 at half speed each (measured: 50 %
# CPU each) while the other core idled; unbound, the kernel spreads them.
set(GADFLY_MPIEXEC_FLAGS --oversubscribe --allow-run-as-root --bind-to none)
# The sanitizer runs (build/debug, below): Open MPI's own allocations live to the end of the
# process, so leak checking is off; UBSan stops at its first report, so that a test fails on it.
set(GADFLY_MPI_ENV "OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;ASAN_OPTIONS=detect_leaks=0;UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
# For the Python drivers of the regression suites (gadfly_regression() in
# regression/CMakeLists.txt): the launcher and its flags as one word list each, and the folder
# of their shared helpers (gadfly_testlib.py, check_summaries.py).
string(REPLACE ";" " " GADFLY_REG_MPIEXEC "${GADFLY_MPIEXEC}")
string(REPLACE ";" " " GADFLY_REG_MPIEXEC_FLAGS "${GADFLY_MPIEXEC_FLAGS}")
set(GADFLY_REG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/regression)

add_library(gadfly_gtest_main STATIC unit/mpi_gtest_main.cpp)
target_link_libraries(gadfly_gtest_main PUBLIC gadfly_lib GTest::gtest)

file(GLOB GADFLY_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp)
foreach(src ${GADFLY_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE gadfly_gtest_main)
  target_compile_definitions(${name} PRIVATE GADFLY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  foreach(np 1 2 3)
    add_test(NAME unit.${name}.np${np}
             COMMAND ${GADFLY_MPIEXEC} ${np} ${GADFLY_MPIEXEC_FLAGS} $<TARGET_FILE:${name}>)
    set_tests_properties(unit.${name}.np${np} PROPERTIES LABELS "unit;mpi" PROCESSORS ${np}
                         ENVIRONMENT "${GADFLY_MPI_ENV}")
  endforeach()
endforeach()

# Sanitizers: the unit tests of the debug preset (AddressSanitizer + UBSan, -O1; scripts/test.sh
# builds it) on 1 and 2 ranks, registered in this build so that the default suite runs them
# (label sanitize; about 2.5 min on 2 cores). Sanitizer regressions are in regression/.
set(GADFLY_DEBUG_DIR ${CMAKE_SOURCE_DIR}/build/debug)
if(NOT GADFLY_SANITIZE)
  foreach(src ${GADFLY_UNIT_TESTS})
    get_filename_component(name ${src} NAME_WE)
    foreach(np 1 2)
      add_test(NAME sanitize.unit.${name}.np${np}
               COMMAND ${GADFLY_MPIEXEC} ${np} ${GADFLY_MPIEXEC_FLAGS}
                       ${GADFLY_DEBUG_DIR}/tests/${name})
      set_tests_properties(sanitize.unit.${name}.np${np} PROPERTIES
                           LABELS "sanitize;unit;mpi" PROCESSORS ${np} TIMEOUT 600
                           ENVIRONMENT "${GADFLY_MPI_ENV}")
    endforeach()
  endforeach()
endif()

# Fuzzing: the libFuzzer targets of the fuzz preset (clang, ASan + UBSan; scripts/test.sh builds
# it) on their seed corpora in fuzz/corpus: 2000 cases each in the default suite (~10 s), 1e5
# each on request (label slow; 5-8 min each on one core). A crash or sanitizer report fails the
# test and leaves the input in the test's work folder.
set(GADFLY_FUZZ_DIR ${CMAKE_SOURCE_DIR}/build/fuzz/tests/fuzz)
if(NOT GADFLY_SANITIZE)
  foreach(target params ic restart)
    foreach(runs 2000 100000)
      set(test fuzz.${target})
      set(labels fuzz)
      if(runs GREATER 2000)
        set(test fuzz.${target}.1e5)
        set(labels "fuzz;slow")
      endif()
      add_test(NAME ${test}
               COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh
                       ${GADFLY_FUZZ_DIR}/fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target}
                       ${CMAKE_CURRENT_BINARY_DIR}/${test} ${runs})
      set_tests_properties(${test} PROPERTIES LABELS "${labels}" TIMEOUT 3600
                           ENVIRONMENT "${GADFLY_MPI_ENV}")
    endforeach()
  endforeach()
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regression/CMakeLists.txt)
  add_subdirectory(regression)
  # MFM regressions and the extremes suite run the executables of the mfm presets
  # (build/mfm*/gadfly) from this (SPH, unit-test) build.
  foreach(sub regression_hydro regression_mfm regression_extreme regression_configs)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
      add_subdirectory(${sub})
    endif()
  endforeach()
endif()

# Python package tests (scripts/ and ics/) under ctest.
if(Python3_EXECUTABLE)
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q ${CMAKE_SOURCE_DIR}/scripts/tests
                   ${CMAKE_SOURCE_DIR}/ics/tests
                   ${CMAKE_CURRENT_SOURCE_DIR}/regression/test_check_summaries.py
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(python.pytest PROPERTIES LABELS "python"
                       ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/scripts:${CMAKE_SOURCE_DIR}/ics")
  # Every third-party module that a .py file imports is named in scripts/requirements.txt.
  add_test(NAME python.imports COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_python_imports.py
                                       --root ${CMAKE_SOURCE_DIR})
  set_tests_properties(python.imports PROPERTIES LABELS "python")
  # Every key of the parameter schema is read outside src/params (none accepted and ignored).
  add_test(NAME params.readers COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_parameter_readers.py
                                       --root ${CMAKE_SOURCE_DIR})
  set_tests_properties(params.readers PROPERTIES LABELS "python")
endif()
