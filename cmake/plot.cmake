# Figures (gnuplot) and the HTML report: ddmr::plot, its link into the CLI, and its tests.
# Included at the end of the top-level CMakeLists.txt, after tests/ has made its targets.
# Dependency order: ddmr::output <- ddmr::plot <- the ddmr CLI.

add_library(ddmr_plot src/reduce.cpp src/plot.cpp src/report.cpp)
add_library(ddmr::plot ALIAS ddmr_plot)
target_link_libraries(ddmr_plot PUBLIC ddmr::output PRIVATE ddmr_warnings)
target_link_libraries(ddmr PRIVATE ddmr::plot)

if(DDMR_BUILD_TESTS)
  # The tests decode every PNG (libpng) and parse every SVG as XML (libxml2).
  find_package(PNG REQUIRED)
  find_package(LibXml2 REQUIRED)
  foreach(t test_reduce test_plot test_report)
    if(TARGET ${t})
      target_link_libraries(${t} PRIVATE ddmr::plot PNG::PNG LibXml2::LibXml2)
    endif()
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
endif()
