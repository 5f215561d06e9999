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
set(GADFLY_HYDRO SPH CACHE STRING "Hydro solver: SPH (MFM arrives with its issue)")
set_property(CACHE GADFLY_HYDRO PROPERTY STRINGS SPH MFM)
set(GADFLY_KERNEL CUBIC CACHE STRING "SPH/MFM kernel: CUBIC, WENDLAND_C2, WENDLAND_C4, WENDLAND_C6")
set_property(CACHE GADFLY_KERNEL PROPERTY STRINGS CUBIC WENDLAND_C2 WENDLAND_C4 WENDLAND_C6)
option(GADFLY_NATIVE "Compile with -march=native (builds run where they are compiled)" ON)
option(GADFLY_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(GADFLY_BUILD_TESTS "Build the GoogleTest unit tests and register the ctest suite" ON)

if(NOT GADFLY_DIM MATCHES "^[123]$")
  message(FATAL_ERROR "GADFLY_DIM=${GADFLY_DIM}: expected 1, 2 or 3 (set -DGADFLY_DIM=3)")
endif()
set(_kernels CUBIC WENDLAND_C2 WENDLAND_C4 WENDLAND_C6)
if(NOT GADFLY_KERNEL IN_LIST _kernels)
  message(FATAL_ERROR "GADFLY_KERNEL=${GADFLY_KERNEL}: expected one of ${_kernels}")
endif()
if(NOT GADFLY_HYDRO STREQUAL "SPH")
  if(GADFLY_HYDRO STREQUAL "MFM")
    message(FATAL_ERROR "GADFLY_HYDRO=MFM is not implemented yet: use -DGADFLY_HYDRO=SPH")
  endif()
  message(FATAL_ERROR "GADFLY_HYDRO=${GADFLY_HYDRO}: expected SPH or MFM")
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
if(GADFLY_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
find_package(Python3 COMPONENTS Interpreter)

message(STATUS "gadfly ${PROJECT_VERSION} configuration summary")
message(STATUS "  GADFLY_DIM=${GADFLY_DIM} GADFLY_HYDRO=${GADFLY_HYDRO} GADFLY_KERNEL=${GADFLY_KERNEL} GADFLY_DOUBLE=${GADFLY_DOUBLE}")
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
find_package(Git QUIET)
set(GADFLY_GIT_HASH "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE _hash
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
  if(_rc EQUAL 0)
    set(GADFLY_GIT_HASH "${_hash}")
  endif()
endif()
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
configure_file(config/build_config.hpp.in ${CMAKE_BINARY_DIR}/generated/gadfly/build_config.hpp @ONLY)

add_library(gadfly_options INTERFACE)
target_include_directories(gadfly_options INTERFACE ${CMAKE_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/generated)
target_compile_options(gadfly_options INTERFACE -Wall -Wextra -Wno-unused-parameter)
if(GADFLY_NATIVE AND NOT GADFLY_SANITIZE)
  target_compile_options(gadfly_options INTERFACE -march=native)
endif()
if(GADFLY_SANITIZE)
  target_compile_options(gadfly_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(gadfly_options INTERFACE -fsanitize=address,undefined)
endif()

# The library: every module folder under src/ except app/.
file(GLOB_RECURSE GADFLY_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(FILTER GADFLY_LIB_SOURCES EXCLUDE REGEX "/src/app/")
add_library(gadfly_lib STATIC ${GADFLY_LIB_SOURCES})
target_link_libraries(gadfly_lib PUBLIC gadfly_options MPI::MPI_CXX hdf5::hdf5 GSL::gsl
                      Eigen3::Eigen PkgConfig::FFTW3)
target_compile_definitions(gadfly_lib PUBLIC ${HDF5_DEFINITIONS})

file(GLOB GADFLY_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/app/*.cpp)
add_executable(gadfly ${GADFLY_APP_SOURCES})
target_link_libraries(gadfly PRIVATE gadfly_lib)

if(GADFLY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
