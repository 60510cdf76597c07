cmake_minimum_required(VERSION 3.22)
project(ddmr VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Energy model of a differential-drive mobile robot driven by DC motors")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(DDMR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DDMR_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(DDMR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DDMR_WERROR "Treat warnings as errors" OFF)
option(DDMR_MPI "Let `ddmr sweep` run under mpirun (needs an MPI, e.g. Debian's libopenmpi-dev)" ON)
option(DDMR_BUILD_FUZZ "Build the libFuzzer targets (clang only; see fuzz/)" OFF)
option(DDMR_TOML_HEADER_ONLY "Compile toml++ into ddmr (so that sanitizers instrument its parser)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(tomlplusplus REQUIRED)
add_library(ddmr_toml INTERFACE)
if(DDMR_TOML_HEADER_ONLY)
  target_include_directories(ddmr_toml INTERFACE
    $<TARGET_PROPERTY:tomlplusplus::tomlplusplus,INTERFACE_INCLUDE_DIRECTORIES>)
  target_compile_definitions(ddmr_toml INTERFACE TOML_HEADER_ONLY=1)
else()
  target_link_libraries(ddmr_toml INTERFACE tomlplusplus::tomlplusplus)
endif()
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_library(ddmr_warnings INTERFACE)
target_compile_options(ddmr_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${DDMR_WERROR}>:-Werror>
                       # GCC 12 reports false -Wrestrict positives inside std::string (GCC bug 105329)
                       $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(DDMR_SANITIZE)
  target_compile_options(ddmr_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=all)
  target_link_options(ddmr_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(DDMR_BUILD_FUZZ)
  # Coverage instrumentation for every ddmr target; the fuzz targets link libFuzzer itself.
  target_compile_options(ddmr_warnings INTERFACE -fsanitize=fuzzer-no-link)
endif()

configure_file(include/ddmr/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/ddmr/version.hpp @ONLY)

# Dependency order (kept): core (models, signals, integrators) <- scenario (TOML I/O)
# <- output (CSV, JSON) <- reproduce (the paper's tests) <- the ddmr CLI.
add_library(ddmr_core
  src/error.cpp src/params.cpp src/signal.cpp src/model.cpp src/profile.cpp src/energy_models.cpp
  src/control.cpp src/simulate.cpp src/compare.cpp src/batch.cpp src/exact.cpp src/interrupt.cpp)
add_library(ddmr::core ALIAS ddmr_core)
# Boost 1.74 uBLAS (Odeint's rosenbrock4) does not compile as C++20; see src/drive_integrators.hpp.
add_library(ddmr_rosenbrock OBJECT src/drive_rosenbrock4.cpp)
set_target_properties(ddmr_rosenbrock PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
target_include_directories(ddmr_rosenbrock PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ddmr_rosenbrock PRIVATE Boost::headers ddmr_warnings)
target_sources(ddmr_core PRIVATE $<TARGET_OBJECTS:ddmr_rosenbrock>)
target_include_directories(ddmr_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
target_link_libraries(ddmr_core PUBLIC Eigen3::Eigen Boost::headers fmt::fmt Threads::Threads
  PRIVATE ddmr_warnings)

add_library(ddmr_scenario src/scenario.cpp)
add_library(ddmr::scenario ALIAS ddmr_scenario)
target_link_libraries(ddmr_scenario PUBLIC ddmr::core PRIVATE ddmr_toml ddmr_warnings)

add_library(ddmr_output src/output.cpp)
add_library(ddmr::output ALIAS ddmr_output)
target_link_libraries(ddmr_output PUBLIC ddmr::scenario nlohmann_json::nlohmann_json
                      PRIVATE ddmr_toml ddmr_warnings)

add_library(ddmr_sweep src/sweep.cpp src/sweep_comm.cpp)
add_library(ddmr::sweep ALIAS ddmr_sweep)
target_link_libraries(ddmr_sweep PUBLIC ddmr::output PRIVATE tomlplusplus::tomlplusplus ddmr_warnings)
if(DDMR_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    target_link_libraries(ddmr_sweep PRIVATE MPI::MPI_CXX)
    target_compile_definitions(ddmr_sweep PRIVATE DDMR_WITH_MPI)
    message(STATUS "ddmr sweep: MPI enabled (${MPI_CXX_LIBRARY_VERSION_STRING})")
  else()
    message(WARNING "DDMR_MPI is ON but no MPI was found: ddmr sweep runs in one process only")
  endif()
endif()

add_library(ddmr_reproduce src/reproduce.cpp)
add_library(ddmr::reproduce ALIAS ddmr_reproduce)
target_link_libraries(ddmr_reproduce PUBLIC ddmr::output PRIVATE ddmr_warnings)

add_executable(ddmr apps/ddmr/main.cpp)
target_link_libraries(ddmr PRIVATE ddmr::reproduce ddmr::sweep CLI11::CLI11 ddmr_warnings)
set_target_properties(ddmr PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/apps/ddmr)

# The fuzz entry points (also replayed by tests/test_fuzz_regressions.cpp) and the fuzz targets.
if(DDMR_BUILD_TESTS OR DDMR_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(DDMR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DDMR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
include(cmake/plot.cmake)
