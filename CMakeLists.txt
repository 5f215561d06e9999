cmake_minimum_required(VERSION 3.21)
project(gadfly VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ---------------------------------------------------------------------------
# Compile-time switches (docs/build-switches.md). They become C++ constants in
# one generated header, build_config.hpp; code branches with if constexpr.
# ---------------------------------------------------------------------------
set(GADFLY_DIM 3 CACHE STRING "Spatial dimension (1, 2 or 3)")
set_property(CACHE GADFLY_DIM PROPERTY STRINGS 1 2 3)
option(GADFLY_DOUBLE "Double precision for hydro fields (positions are always double)" ON)
set(GADFLY_HYDRO SPH CACHE STRING "Hydro solver: SPH or MFM (meshless finite mass)")
set_property(CACHE GADFLY_HYDRO PROPERTY STRINGS SPH MFM)
set(GADFLY_KERNEL CUBIC CACHE STRING "SPH/MFM kernel: CUBIC, WENDLAND_C2, WENDLAND_C4, WENDLAND_C6")
set_property(CACHE GADFLY_KERNEL PROPERTY STRINGS CUBIC WENDLAND_C2 WENDLAND_C4 WENDLAND_C6)
set(GADFLY_RIEMANN "" CACHE STRING "MFM Riemann solver: HLLC (default, GIZMO's chain), HLL or EXACT")
set_property(CACHE GADFLY_RIEMANN PROPERTY STRINGS HLLC HLL EXACT)
set(GADFLY_LIMITER "" CACHE STRING "MFM slope limiters: GIZMO (default), AREPO, TVD or NONE")
set_property(CACHE GADFLY_LIMITER PROPERTY STRINGS GIZMO AREPO TVD NONE)
option(GADFLY_NATIVE "Compile with -march=native (builds run where they are compiled)" ON)
option(GADFLY_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(GADFLY_BUILD_TESTS "Build the GoogleTest unit tests and register the ctest suite" ON)
option(GADFLY_FUZZ "Build the libFuzzer targets of tests/fuzz (clang++; preset fuzz)" OFF)
option(GADFLY_OPENMP "Threads within a rank (OpenMP; OMP_NUM_THREADS, default 1)" ON)

if(NOT GADFLY_DIM MATCHES "^[123]$")
  message(FATAL_ERROR "GADFLY_DIM=${GADFLY_DIM}: expected 1, 2 or 3 (set -DGADFLY_DIM=3)")
endif()
set(_kernels CUBIC WENDLAND_C2 WENDLAND_C4 WENDLAND_C6)
if(NOT GADFLY_KERNEL IN_LIST _kernels)
  message(FATAL_ERROR "GADFLY_KERNEL=${GADFLY_KERNEL}: expected one of ${_kernels}")
endif()
if(NOT GADFLY_HYDRO MATCHES "^(SPH|MFM)$")
  message(FATAL_ERROR "GADFLY_HYDRO=${GADFLY_HYDRO}: expected SPH or MFM")
endif()
# The Riemann solver and the limiters belong to MFM: naming one for SPH is a mistake.
if(GADFLY_HYDRO STREQUAL "SPH")
  foreach(_switch GADFLY_RIEMANN GADFLY_LIMITER)
    if(NOT "${${_switch}}" STREQUAL "")
      message(FATAL_ERROR "${_switch}=${${_switch}} applies to GADFLY_HYDRO=MFM only; this build "
                          "is SPH (unset it, or set -DGADFLY_HYDRO=MFM)")
    endif()
  endforeach()
  set(GADFLY_RIEMANN_EFFECTIVE HLLC)
  set(GADFLY_LIMITER_EFFECTIVE GIZMO)
else()
  set(GADFLY_RIEMANN_EFFECTIVE ${GADFLY_RIEMANN})
  set(GADFLY_LIMITER_EFFECTIVE ${GADFLY_LIMITER})
  if(GADFLY_RIEMANN_EFFECTIVE STREQUAL "")
    set(GADFLY_RIEMANN_EFFECTIVE HLLC)
  endif()
  if(GADFLY_LIMITER_EFFECTIVE STREQUAL "")
    set(GADFLY_LIMITER_EFFECTIVE GIZMO)
  endif()
  if(NOT GADFLY_RIEMANN_EFFECTIVE MATCHES "^(HLLC|HLL|EXACT)$")
    message(FATAL_ERROR "GADFLY_RIEMANN=${GADFLY_RIEMANN}: expected HLLC, HLL or EXACT")
  endif()
  if(NOT GADFLY_LIMITER_EFFECTIVE MATCHES "^(GIZMO|AREPO|TVD|NONE)$")
    message(FATAL_ERROR "GADFLY_LIMITER=${GADFLY_LIMITER}: expected GIZMO, AREPO, TVD or NONE")
  endif()
  # MFM conserves mass, momentum and energy to round-off only with double accumulators.
  if(NOT GADFLY_DOUBLE)
    message(FATAL_ERROR "GADFLY_HYDRO=MFM needs GADFLY_DOUBLE=ON (its exact pairwise "
                        "conservation is a double-precision property)")
  endif()
endif()
set(GADFLY_CONFIG_NAME "" CACHE STRING "Name of the configuration in config/ this build came from")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ---------------------------------------------------------------------------
# Dependencies (Debian packages: see scripts/setup.sh)
# ---------------------------------------------------------------------------
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(GSL REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
# FFTW's MPI interface (libfftw3-mpi-dev) has no pkg-config file: the library next to fftw3's.
find_library(FFTW3_MPI_LIBRARY NAMES fftw3_mpi HINTS ${FFTW3_LIBRARY_DIRS} REQUIRED)
# FFTW's threads (libfftw3-dev): on OpenMP's own threads where gadfly has them, else POSIX
# threads (then one thread: threads::count() is 1 without OpenMP).
if(GADFLY_OPENMP)
  find_library(FFTW3_THREADS_LIBRARY NAMES fftw3_omp HINTS ${FFTW3_LIBRARY_DIRS} REQUIRED)
else()
  find_library(FFTW3_THREADS_LIBRARY NAMES fftw3_threads HINTS ${FFTW3_LIBRARY_DIRS} REQUIRED)
endif()
if(GADFLY_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
# The Python of scripts/setup.sh (build/venv, made from scripts/requirements.txt) unless one is
# given: the tests then import exactly what requirements.txt installs.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS ${CMAKE_SOURCE_DIR}/build/venv/bin/python)
  set(Python3_EXECUTABLE ${CMAKE_SOURCE_DIR}/build/venv/bin/python)
endif()
find_package(Python3 COMPONENTS Interpreter)

message(STATUS "gadfly ${PROJECT_VERSION} configuration summary")
message(STATUS "  GADFLY_DIM=${GADFLY_DIM} GADFLY_HYDRO=${GADFLY_HYDRO} GADFLY_KERNEL=${GADFLY_KERNEL} GADFLY_DOUBLE=${GADFLY_DOUBLE}")
if(GADFLY_HYDRO STREQUAL "MFM")
  message(STATUS "  GADFLY_RIEMANN=${GADFLY_RIEMANN_EFFECTIVE} GADFLY_LIMITER=${GADFLY_LIMITER_EFFECTIVE}")
endif()
message(STATUS "  build type:  ${CMAKE_BUILD_TYPE}  native=${GADFLY_NATIVE} sanitize=${GADFLY_SANITIZE}")
message(STATUS "  MPI:         ${MPI_CXX_VERSION}")
message(STATUS "  HDF5:        ${HDF5_VERSION} (parallel: ${HDF5_IS_PARALLEL})")
message(STATUS "  GSL:         ${GSL_VERSION}")
message(STATUS "  FFTW3:       ${FFTW3_VERSION}")
message(STATUS "  Eigen3:      ${Eigen3_VERSION}")
message(STATUS "  GoogleTest:  ${GTest_FOUND}")
message(STATUS "  Python3:     ${Python3_EXECUTABLE}")

# ---------------------------------------------------------------------------
# Generated configuration header
# ---------------------------------------------------------------------------
# The git commit: written at every build (cmake/git_hash.cmake, only when it changed), so that
# a binary reports the commit it was built from, not that of its last configure.
find_package(Git QUIET)
set(GADFLY_GIT_HASH_HEADER ${CMAKE_BINARY_DIR}/generated/gadfly/git_hash.hpp)
set(GADFLY_GIT_HASH_COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
    -DGIT_EXECUTABLE=${GIT_EXECUTABLE} -DOUT=${GADFLY_GIT_HASH_HEADER}
    -P ${CMAKE_SOURCE_DIR}/cmake/git_hash.cmake)
execute_process(COMMAND ${GADFLY_GIT_HASH_COMMAND})
add_custom_target(gadfly_git_hash COMMAND ${GADFLY_GIT_HASH_COMMAND}
                  BYPRODUCTS ${GADFLY_GIT_HASH_HEADER} VERBATIM)
if(GADFLY_DOUBLE)
  set(GADFLY_DOUBLE_CXX true)
else()
  set(GADFLY_DOUBLE_CXX false)
endif()
set(_kernel_enum_CUBIC Cubic)
set(_kernel_enum_WENDLAND_C2 WendlandC2)
set(_kernel_enum_WENDLAND_C4 WendlandC4)
set(_kernel_enum_WENDLAND_C6 WendlandC6)
set(GADFLY_KERNEL_ENUM ${_kernel_enum_${GADFLY_KERNEL}})
set(_riemann_enum_HLLC Hllc)
set(_riemann_enum_HLL Hll)
set(_riemann_enum_EXACT Exact)
set(GADFLY_RIEMANN_ENUM ${_riemann_enum_${GADFLY_RIEMANN_EFFECTIVE}})
set(_limiter_enum_GIZMO Gizmo)
set(_limiter_enum_AREPO Arepo)
set(_limiter_enum_TVD Tvd)
set(_limiter_enum_NONE None)
set(GADFLY_LIMITER_ENUM ${_limiter_enum_${GADFLY_LIMITER_EFFECTIVE}})
configure_file(config/build_config.hpp.in ${CMAKE_BINARY_DIR}/generated/gadfly/build_config.hpp @ONLY)

add_library(gadfly_options INTERFACE)
target_include_directories(gadfly_options INTERFACE ${CMAKE_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/generated)
# -fopenmp-simd: the "#pragma omp simd" loops (e.g. the gravity interaction lists) vectorise
# their reductions; no OpenMP runtime. -fno-math-errno: sqrt need not set errno (nothing reads
# it), so loops with sqrt vectorise instead of calling libm per element.
target_compile_options(gadfly_options INTERFACE -Wall -Wextra -Wno-unused-parameter -fopenmp-simd
                                                -fno-math-errno)
if(GADFLY_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  target_link_libraries(gadfly_options INTERFACE OpenMP::OpenMP_CXX)
endif()
if(GADFLY_NATIVE AND NOT GADFLY_SANITIZE AND NOT GADFLY_FUZZ)
  target_compile_options(gadfly_options INTERFACE -march=native)
endif()
if(GADFLY_SANITIZE OR GADFLY_FUZZ)
  target_compile_options(gadfly_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(gadfly_options INTERFACE -fsanitize=address,undefined)
endif()
if(GADFLY_FUZZ)  # coverage instrumentation of the library for libFuzzer
  target_compile_options(gadfly_options INTERFACE -fsanitize=fuzzer-no-link)
endif()

# The library: every module folder under src/ except app/.
file(GLOB_RECURSE GADFLY_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(FILTER GADFLY_LIB_SOURCES EXCLUDE REGEX "/src/app/")
add_library(gadfly_lib STATIC ${GADFLY_LIB_SOURCES})
add_dependencies(gadfly_lib gadfly_git_hash)
target_link_libraries(gadfly_lib PUBLIC gadfly_options MPI::MPI_CXX hdf5::hdf5 GSL::gsl
                      Eigen3::Eigen ${FFTW3_MPI_LIBRARY} ${FFTW3_THREADS_LIBRARY} PkgConfig::FFTW3)
target_compile_definitions(gadfly_lib PUBLIC ${HDF5_DEFINITIONS})

file(GLOB GADFLY_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/app/*.cpp)
add_executable(gadfly ${GADFLY_APP_SOURCES})
add_dependencies(gadfly gadfly_git_hash)
target_link_libraries(gadfly PRIVATE gadfly_lib)

if(GADFLY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GADFLY_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
