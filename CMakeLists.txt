cmake_minimum_required(VERSION 3.22)
project(agedem VERSION 0.1.0 LANGUAGES CXX)

# agedem: event-scheduled accelerated-time DEM for static fatigue of bonded grains.
# One library target per module; dependencies point one way:
#   app -> scene -> engine, corrosion, surface ;  corrosion -> engine ;  FFTW only in surface.
# scenarios/ holds scene files only (TOML), no code.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AGEDEM_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(AGEDEM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AGEDEM_OPENMP "Use OpenMP threads in the force and integration loops" ON)
# MPI only distributes the independent runs of `agedem sweep` and `agedem calibrate` over
# processes (app/ alone links it); without it both commands run in one process.
option(AGEDEM_MPI "Distribute sweeps and calibrations over MPI ranks when MPI is found" ON)

add_library(agedem_warnings INTERFACE)
target_compile_options(agedem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
if(AGEDEM_WERROR)
  target_compile_options(agedem_warnings INTERFACE -Werror)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(SUNDIALS REQUIRED COMPONENTS cvode nvecserial)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(NLopt REQUIRED)  # calibration optimiser (BOBYQA, Nelder-Mead): libnlopt-dev
if(AGEDEM_MPI)
  find_package(MPI COMPONENTS CXX)  # the C API, called from C++
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
if(AGEDEM_OPENMP)
  find_package(OpenMP REQUIRED)
endif()

add_subdirectory(engine)
add_subdirectory(surface)
add_subdirectory(corrosion)
add_subdirectory(scene)
add_subdirectory(app)

if(AGEDEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
