# Benchmarks and the integrator accuracy table (docs/integrators.md). Both link the core only:
# their scenarios are built in code (bench_cases.hpp), not read from TOML.

# Wall time of ddmr::simulate per scenario and method (Google Benchmark); `make bench` runs it.
add_executable(ddmr_bench bench_simulate.cpp bench_exact.cpp bench_endurance.cpp)
target_link_libraries(ddmr_bench PRIVATE ddmr::sweep benchmark::benchmark benchmark::benchmark_main
                      ddmr_warnings)

# Boost 1.74 uBLAS (Odeint's rosenbrock4) does not compile as C++20, so the run with Boost's own,
# uncorrected Rosenbrock coefficients lives in its own C++17 translation unit.
add_library(ddmr_bench_uncorrected OBJECT uncorrected_rosenbrock4.cpp)
set_target_properties(ddmr_bench_uncorrected PROPERTIES CXX_STANDARD 17)
target_link_libraries(ddmr_bench_uncorrected PRIVATE ddmr::sim ddmr_warnings)

# Steps, work, wall time and energy error of each method against tolerance, as a Markdown table.
add_executable(ddmr_integrator_accuracy integrator_accuracy.cpp
               $<TARGET_OBJECTS:ddmr_bench_uncorrected>)
target_link_libraries(ddmr_integrator_accuracy PRIVATE ddmr::sim ddmr_warnings)

# Per-scenario cost (summary only) and sweep throughput; bench/compare.sh reads its JSON.
add_executable(ddmr_bench_batch bench_batch.cpp)
target_link_libraries(ddmr_bench_batch PRIVATE ddmr::sweep benchmark::benchmark
                      benchmark::benchmark_main ddmr_warnings)

# ---- ddmr optimize: the closed form and the collocation (Google Benchmark, CPU time)
add_executable(ddmr_bench_optimize bench_optimize.cpp)
target_link_libraries(ddmr_bench_optimize PRIVATE ddmr::optimize benchmark::benchmark
                      benchmark::benchmark_main ddmr_warnings)
# ---- end ddmr optimize
# ---- fit: the least-squares engine of `ddmr fit` on a 10-s log at 1 kHz (docs/fit.md, "Speed")
add_executable(ddmr_bench_fit bench_fit.cpp)
target_link_libraries(ddmr_bench_fit PRIVATE ddmr::fit benchmark::benchmark
                      benchmark::benchmark_main ddmr_warnings)
target_compile_definitions(ddmr_bench_fit PRIVATE DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# ---- missions: the speed planner (plan_speed, SpeedPlan::at) on a 201-segment path
add_executable(ddmr_bench_speed_plan bench_speed_plan.cpp)
target_link_libraries(ddmr_bench_speed_plan PRIVATE ddmr::inputs benchmark::benchmark
                      benchmark::benchmark_main ddmr_warnings)
# ---- end missions: the speed planner
# ---- followers: the path followers' laws and a follower run (docs/followers.md, "Speed")
add_executable(ddmr_bench_follower bench_follower.cpp)
target_link_libraries(ddmr_bench_follower PRIVATE ddmr::sim benchmark::benchmark
                      benchmark::benchmark_main ddmr_warnings)
# ---- end followers
# ---- mission: a 10-leg, 60-s pure-pursuit mission, summary only (docs/mission.md, "Speed")
add_executable(ddmr_bench_mission bench_mission.cpp)
target_link_libraries(ddmr_bench_mission PRIVATE ddmr::mission benchmark::benchmark
                      benchmark::benchmark_main ddmr_warnings)
# ---- end mission
# ---- missions: the path queries of the followers (docs/paths.md)
add_executable(ddmr_bench_path bench_path.cpp)
target_link_libraries(ddmr_bench_path PRIVATE ddmr::inputs benchmark::benchmark
                      benchmark::benchmark_main ddmr_warnings)
# ---- end missions: paths
# ---- the geared warehouse robot of issue 24 (docs/performance.md), CPU time per run
add_executable(ddmr_bench_warehouse bench_warehouse.cpp)
target_link_libraries(ddmr_bench_warehouse PRIVATE ddmr::sim ddmr::mission benchmark::benchmark
                      benchmark::benchmark_main ddmr_warnings)
