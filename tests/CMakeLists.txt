find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per module, mirroring src/ (tests/test_X.cpp tests src/X.cpp).
function(ddmr_add_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE ddmr::reproduce GTest::gtest GTest::gtest_main ddmr_warnings)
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
