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

# The Python module (python/, docs/python.md): ON by default when Python and pybind11 are found.
# Debian's interpreter (/usr/bin/python3, which has numpy) wins over another python3 on PATH.
# A module is a shared library, so the static layer libraries are built position-independent.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
# (not by default in a sanitizer or fuzz build: Python would need the ASan runtime preloaded)
set(ddmr_python_default ${pybind11_FOUND})
if(DDMR_SANITIZE OR DDMR_BUILD_FUZZ)
  set(ddmr_python_default OFF)
endif()
option(DDMR_BUILD_PYTHON "Build the Python module ddmr (pybind11)" ${ddmr_python_default})
if(DDMR_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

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
include(GNUInstallDirs)

add_library(ddmr_warnings INTERFACE)
target_compile_options(ddmr_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${DDMR_WERROR}>:-Werror>
                       # GCC 12 reports false -Wrestrict positives inside std::string (GCC bug 105329)
                       $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(DDMR_SANITIZE)
  target_compile_options(ddmr_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=all)
  target_link_options(ddmr_warnings INTERFACE -fsanitize=address,undefined)
  # line tables only: the sanitizers' reports keep function, file and line (inlined frames too),
  # and -O2 objects compile ~20% faster and link smaller than with full debug info
  target_compile_options(ddmr_warnings INTERFACE $<$<CXX_COMPILER_ID:Clang>:-gline-tables-only>)
endif()
# Coverage instrumentation for the code the fuzz targets run (the layers and the fuzz entries; the
# fuzz targets link libFuzzer itself). Not the tests' own objects: they are not fuzzed, and the
# instrumentation costs 15 % of their compile time (the ASan runtime provides the hooks).
add_library(ddmr_fuzz_coverage INTERFACE)
if(DDMR_BUILD_FUZZ)
  target_compile_options(ddmr_fuzz_coverage INTERFACE -fsanitize=fuzzer-no-link)
endif()

configure_file(include/ddmr/base/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/ddmr/base/version.hpp @ONLY)

# The layers, one folder and one target each, lowest first (docs/design.md, "Layers"); a layer
# links only the layers below it, and tests/test_layers.cpp checks that no header or source
# includes a higher layer.
#   base <- numerics <- model <- inputs <- sim <- scenario <- io <- report <- optimize <- mission
#   <- sweep <- paper <- fit <- apps  (fit: measured data, least squares, motor datasheets' report)
function(ddmr_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(ddmr_${name} ${L_SOURCES})
  add_library(ddmr::${name} ALIAS ddmr_${name})
  target_include_directories(ddmr_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(ddmr_${name} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE} ddmr_warnings
                        ddmr_fuzz_coverage)
  set_target_properties(ddmr_${name} PROPERTIES EXPORT_NAME ${name})
endfunction()

ddmr_layer(base SOURCES src/base/error.cpp src/base/interrupt.cpp src/base/text.cpp
  src/base/thread_pool.cpp PUBLIC fmt::fmt Threads::Threads)
# Generic integrators (header only): they know nothing of robots.
add_library(ddmr_numerics INTERFACE)
add_library(ddmr::numerics ALIAS ddmr_numerics)
target_link_libraries(ddmr_numerics INTERFACE ddmr::base Boost::headers)
set_target_properties(ddmr_numerics PROPERTIES EXPORT_NAME numerics)
ddmr_layer(model SOURCES src/model/params.cpp src/model/power_terms.cpp src/model/battery.cpp
  src/model/datasheet.cpp src/model/motor_curve.cpp
  PUBLIC ddmr::numerics)
ddmr_layer(inputs SOURCES src/inputs/signal.cpp src/inputs/profile.cpp
  src/inputs/path.cpp  # missions: paths (docs/paths.md)
  src/inputs/speed_plan.cpp  # missions: speed plans (docs/speed_plan.md)
  PUBLIC ddmr::model)
ddmr_layer(sim
  SOURCES src/sim/scenario.cpp src/sim/energy_models.cpp src/sim/control.cpp src/sim/simulate.cpp
          src/sim/compare.cpp src/sim/batch.cpp src/sim/run.cpp src/sim/exact_run.cpp
          src/sim/exact_scan.cpp
          src/sim/exact_control.cpp  # the exact path under speed control (docs/exact.md)
          src/sim/exact_control_scan.cpp
          src/sim/exact_control_modes.cpp  # its power-train modes, frames and events
          src/sim/keys.cpp
          src/sim/drive_terms.cpp  # the drive's terms, and what declines a closed form
          src/sim/validate.cpp src/sim/endurance.cpp
  PUBLIC ddmr::inputs Eigen3::Eigen Threads::Threads)
# Boost 1.74 uBLAS (Odeint's rosenbrock4) does not compile as C++20; see src/sim/drive_integrators.hpp.
add_library(ddmr_rosenbrock OBJECT src/sim/drive_rosenbrock4.cpp)
set_target_properties(ddmr_rosenbrock PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
target_include_directories(ddmr_rosenbrock PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ddmr_rosenbrock PRIVATE Boost::headers ddmr_warnings ddmr_fuzz_coverage)
target_sources(ddmr_sim PRIVATE $<TARGET_OBJECTS:ddmr_rosenbrock>)
# The core of earlier versions: everything a physics test needs, without I/O.
add_library(ddmr::core ALIAS ddmr_sim)
# ---- followers: the path followers of missions (docs/followers.md)
target_sources(ddmr_inputs PRIVATE src/inputs/follower.cpp)
# ---- end followers

ddmr_layer(scenario
  SOURCES src/scenario/load.cpp src/scenario/collect.cpp src/scenario/resolve.cpp
          src/scenario/values.cpp src/scenario/signals.cpp src/scenario/motion.cpp
          src/scenario/table_csv.cpp src/scenario/toml_text.cpp src/scenario/write.cpp
          src/scenario/battery.cpp
          src/scenario/datasheet.cpp
          src/scenario/keys.cpp
          src/scenario/overlay.cpp
          src/scenario/path_csv.cpp  # missions: path files (docs/paths.md)
  PUBLIC ddmr::sim PRIVATE ddmr_toml)
ddmr_layer(io SOURCES src/io/atomic_file.cpp src/io/output.cpp src/io/output_dir.cpp src/io/endurance_output.cpp
  PUBLIC ddmr::scenario nlohmann_json::nlohmann_json PRIVATE ddmr_toml)
ddmr_layer(report SOURCES src/report/reduce.cpp src/report/csv_reader.cpp src/report/figure_specs.cpp
          src/report/gnuplot.cpp src/report/plot.cpp src/report/report.cpp
          src/report/xy_plot.cpp
  PUBLIC ddmr::io)
# ---- optimize: minimum-energy motion (Ipopt, found with pkg-config `ipopt`)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
ddmr_layer(optimize SOURCES src/optimize/path_model.cpp src/optimize/collocation.cpp
          src/optimize/optimize.cpp src/optimize/optimize_run.cpp src/optimize/optimize_plot.cpp
  PUBLIC ddmr::report PRIVATE PkgConfig::IPOPT ddmr_toml)
# ---- end optimize
# ---- mission: legs of paths driven by a follower (docs/mission.md)
ddmr_layer(mission SOURCES src/mission/collect.cpp src/mission/load.cpp src/mission/run.cpp
          src/mission/mission_output.cpp src/mission/mission_plot.cpp
          src/mission/mission_folder.cpp src/mission/mission_report.cpp
  PUBLIC ddmr::report PRIVATE ddmr_toml)
# ---- end mission
ddmr_layer(sweep SOURCES src/sweep/spec.cpp src/sweep/scheduler.cpp src/sweep/writer.cpp
          src/sweep/sweep_comm.cpp src/sweep/mission_runs.cpp
  PUBLIC ddmr::io ddmr::mission PRIVATE ddmr_toml)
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
ddmr_layer(paper SOURCES src/paper/reproduce.cpp PUBLIC ddmr::io)
# ---- fit: `ddmr fit` and `ddmr motor` (docs/fit.md); Ceres Solver 2.1 (Debian's libceres-dev)
find_package(Ceres 2.1 REQUIRED)
ddmr_layer(fit SOURCES src/fit/data.cpp src/fit/fit.cpp src/fit/fit_output.cpp src/fit/motor_sheet.cpp
  src/fit/synth.cpp
  PUBLIC ddmr::report PRIVATE Ceres::ceres)

# ddmr::ddmr: every layer, for a program that uses the library whole (find_package(ddmr)).
add_library(ddmr_all INTERFACE)
add_library(ddmr::ddmr ALIAS ddmr_all)
target_link_libraries(ddmr_all INTERFACE ddmr::paper ddmr::report ddmr::sweep)
target_link_libraries(ddmr_all INTERFACE ddmr::fit)
target_link_libraries(ddmr_all INTERFACE ddmr::mission)
set_target_properties(ddmr_all PROPERTIES EXPORT_NAME ddmr)

add_executable(ddmr apps/ddmr/main.cpp apps/ddmr/command_line.cpp)
target_link_libraries(ddmr PRIVATE ddmr::paper ddmr::report ddmr::sweep ddmr::optimize CLI11::CLI11
                      ddmr_warnings)
target_link_libraries(ddmr PRIVATE ddmr::fit)
target_link_libraries(ddmr PRIVATE ddmr::mission)
set_target_properties(ddmr PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/apps/ddmr)

# The fuzz entry points (also replayed by tests/apps/test_fuzz_regressions.cpp) and the fuzz targets.
if(DDMR_BUILD_TESTS OR DDMR_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(DDMR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DDMR_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(DDMR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
include(cmake/install.cmake)
