find_package(GTest REQUIRED)
include(GoogleTest)

# tests/LAYER/test_X.cpp tests src/LAYER/X.cpp and links only ddmr::LAYER (and what it links), so a
# layer's tests build without the layers above it. tests/apps/ run the executable end to end.
function(ddmr_add_test layer name)
  add_executable(${name} ${layer}/${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(layer STREQUAL "apps")
    target_link_libraries(${name} PRIVATE ddmr::paper ddmr::report ddmr::sweep ddmr::fit
                          ddmr::mission)
  else()
    target_link_libraries(${name} PRIVATE ddmr::${layer})
  endif()
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ddmr_warnings)
  target_compile_definitions(${name} PRIVATE
    DDMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DDMR_EXE="$<TARGET_FILE:ddmr>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

set(ddmr_test_layers base numerics model inputs sim scenario io report optimize sweep paper apps)
list(APPEND ddmr_test_layers fit)  # ---- fit (docs/fit.md)
list(APPEND ddmr_test_layers mission)  # ---- mission (docs/mission.md)
foreach(layer ${ddmr_test_layers})
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/test_*.cpp)
  foreach(src ${test_sources})
    get_filename_component(name ${src} NAME_WE)
    ddmr_add_test(${layer} ${name})
  endforeach()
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
target_link_libraries(test_fuzz_regressions PRIVATE ddmr_fuzz_entries ddmr_toml)
# The one TOML path (ddmr/scenario/toml_text.hpp) is tested on toml++'s own documents.
target_link_libraries(test_toml_text PRIVATE ddmr_toml)

# The tests decode every PNG (libpng) and parse every SVG as XML (libxml2).
find_package(PNG REQUIRED)
find_package(LibXml2 REQUIRED)
foreach(t test_reduce test_plot test_report)
  target_link_libraries(${t} PRIVATE ddmr::paper PNG::PNG LibXml2::LibXml2)
endforeach()

# The report in headless Chromium (tests/browser/report.test.mjs, playwright-core from npm,
# installed by scripts/install-deps.sh into tests/browser/node_modules).
find_program(DDMR_NODE node)
find_program(DDMR_CHROMIUM NAMES chromium chromium-browser)
if(DDMR_NODE AND DDMR_CHROMIUM)
  add_test(NAME ReportBrowser.OpensInHeadlessChromium
           COMMAND ${DDMR_NODE} ${PROJECT_SOURCE_DIR}/tests/browser/report.test.mjs
                   $<TARGET_FILE:ddmr> ${DDMR_CHROMIUM} ${CMAKE_CURRENT_BINARY_DIR}/browser-test)
  set_tests_properties(ReportBrowser.OpensInHeadlessChromium PROPERTIES TIMEOUT 600)
else()
  message(WARNING "node or chromium not found: the browser test of report.html is left out; "
                  "run scripts/install-deps.sh")
endif()

# test_scenario also checks that examples/paper_*.toml hold the paper layer's own runs.
target_link_libraries(test_scenario PRIVATE ddmr::paper)

# `cmake --install` into a fresh prefix, then a project outside the tree that uses
# find_package(ddmr) and ddmr::ddmr (tests/install/).
add_test(NAME Install.ConsumerProject
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/run.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/install-test ${CMAKE_CXX_COMPILER})
set_tests_properties(Install.ConsumerProject PROPERTIES TIMEOUT 600)
