find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per module, mirroring src/ (tests/test_X.cpp tests src/X.cpp).
# Tests of the core modules link the core only, so they build without the I/O layers.
set(core_tests test_error test_params test_signal test_model test_integrator test_simulate
  test_profile test_energy_models test_control test_compare test_batch)
function(ddmr_add_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  if(name IN_LIST core_tests)
    target_link_libraries(${name} PRIVATE ddmr::core)
  else()
    target_link_libraries(${name} PRIVATE ddmr::reproduce ddmr::sweep)
  endif()
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ddmr_warnings)
  target_compile_definitions(${name} PRIVATE
    DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DDMR_EXE="$<TARGET_FILE:ddmr>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${test_sources})
  get_filename_component(name ${src} NAME_WE)
  ddmr_add_test(${name})
endforeach()

# It instantiates Odeint's rosenbrock4, whose uBLAS (Boost 1.74) does not compile as C++20.
set_target_properties(test_integrator PROPERTIES CXX_STANDARD 17)

# The sweep's MPI test runs `mpirun -n 2 ddmr sweep` when ddmr was built with MPI.
if(TARGET test_sweep AND MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(test_sweep PRIVATE DDMR_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# test_batch replaces the global operator new/delete with malloc/free to count allocations; GCC 12
# cannot see that the pair matches.
if(TARGET test_batch AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_batch PRIVATE -Wno-mismatched-new-delete)
endif()

# The fuzz entry points, replayed on the kept inputs (fuzz/fuzz_entries.hpp).
target_link_libraries(test_fuzz_regressions PRIVATE ddmr_fuzz_entries)
