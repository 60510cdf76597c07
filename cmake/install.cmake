# `cmake --install BUILD [--prefix DIR]`: the ddmr executable, the public headers, the layer
# libraries and a CMake package, so that another project can write
#
#   find_package(ddmr REQUIRED)
#   target_link_libraries(app PRIVATE ddmr::ddmr)      # or one layer, e.g. ddmr::sim
#
# tests/install/ builds such a consumer against an installed tree (test Install.ConsumerProject).
include(CMakePackageConfigHelpers)

set(DDMR_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ddmr)
set(ddmr_installed_libs ddmr_base ddmr_numerics ddmr_model ddmr_inputs ddmr_sim ddmr_scenario
    ddmr_io ddmr_report ddmr_sweep ddmr_paper ddmr_fit ddmr_all
    ddmr_mission
    # link-only interfaces of the static libraries (warning flags carry the sanitizer link flags)
    ddmr_warnings ddmr_toml ddmr_fuzz_coverage)
install(TARGETS ddmr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${ddmr_installed_libs} EXPORT ddmrTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/ddmr DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.hpp")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/ddmr/base/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ddmr/base)
install(EXPORT ddmrTargets NAMESPACE ddmr:: DESTINATION ${DDMR_CMAKE_DIR})

set(DDMR_PACKAGE_WITH_MPI OFF)
if(TARGET MPI::MPI_CXX AND MPI_CXX_FOUND)
  set(DDMR_PACKAGE_WITH_MPI ON)
endif()
configure_package_config_file(cmake/ddmrConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/ddmrConfig.cmake INSTALL_DESTINATION ${DDMR_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ddmrConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ddmrConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/ddmrConfigVersion.cmake
        DESTINATION ${DDMR_CMAKE_DIR})
