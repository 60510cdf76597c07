# The fuzz entry points, shared by the libFuzzer targets and the regression replay test.
add_library(ddmr_fuzz_entries STATIC fuzz_entries.cpp)
target_include_directories(ddmr_fuzz_entries PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ddmr_fuzz_entries PUBLIC ddmr::sweep PRIVATE ddmr_warnings ddmr_fuzz_coverage)
target_link_libraries(ddmr_fuzz_entries PUBLIC ddmr::fit)  # ---- fit: data_csv
target_link_libraries(ddmr_fuzz_entries PUBLIC ddmr::mission)  # ---- mission

if(DDMR_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DDMR_BUILD_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  # One executable per entry point, named fuzz_NAME after its corpus folder.
  function(ddmr_add_fuzz_target name entry)
    add_executable(fuzz_${name} fuzz_main.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE DDMR_FUZZ_ENTRY=${entry})
    target_link_libraries(fuzz_${name} PRIVATE ddmr_fuzz_entries ddmr_warnings ddmr_fuzz_coverage)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endfunction()
  ddmr_add_fuzz_target(scenario scenario_file)
  ddmr_add_fuzz_target(set set_arguments)
  ddmr_add_fuzz_target(table_csv table_csv)
  ddmr_add_fuzz_target(sweep_file sweep_file)
  ddmr_add_fuzz_target(data_csv data_csv)
  ddmr_add_fuzz_target(mission mission_file)
  ddmr_add_fuzz_target(path_csv path_csv)  # ---- missions: path files
endif()
