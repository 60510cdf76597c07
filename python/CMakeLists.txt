# The Python module `ddmr` (docs/python.md): a package folder build/python/ddmr/ holding the
# extension _ddmr (pybind11), __init__.py and the type stubs, so that
#   PYTHONPATH=build/python /usr/bin/python3 -c "import ddmr"
# works from the build tree, and `cmake --install` copies the same folder to DDMR_PYTHON_INSTALL_DIR.
set(DDMR_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where `cmake --install` puts the Python package ddmr, relative to the prefix")
set(ddmr_py_dir ${PROJECT_BINARY_DIR}/python/ddmr)
message(STATUS "ddmr Python module: for ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, numpy "
               "${Python3_NumPy_VERSION}, pybind11 ${pybind11_VERSION}) into ${ddmr_py_dir}")

pybind11_add_module(ddmr_python MODULE
  src/module.cpp src/convert.cpp src/scenario.cpp src/run.cpp src/batch.cpp src/optimize.cpp src/fit.cpp src/mission.cpp)
target_link_libraries(ddmr_python PRIVATE ddmr::io ddmr::sweep ddmr::optimize ddmr::fit ddmr::mission Python3::NumPy ddmr_warnings)
target_include_directories(ddmr_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set_target_properties(ddmr_python PROPERTIES
  OUTPUT_NAME _ddmr
  LIBRARY_OUTPUT_DIRECTORY ${ddmr_py_dir}
  CXX_VISIBILITY_PRESET hidden)

# The pure-Python files next to the extension (copied at build time, so an edit shows up).
set(ddmr_py_files ddmr/__init__.py ddmr/__init__.pyi ddmr/py.typed)
foreach(f ${ddmr_py_files})
  add_custom_command(TARGET ddmr_python POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${ddmr_py_dir}/
    VERBATIM)
endforeach()

install(TARGETS ddmr_python LIBRARY DESTINATION ${DDMR_PYTHON_INSTALL_DIR}/ddmr)
install(FILES ${ddmr_py_files} DESTINATION ${DDMR_PYTHON_INSTALL_DIR}/ddmr)

# tests/python with Debian's pytest, one CTest test per file (they run in parallel). pytest's exit
# code 5 ("no tests collected") is non-zero, so CTest counts it as a failure, as any other.
if(DDMR_BUILD_TESTS)
  file(GLOB ddmr_py_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
  foreach(t ${ddmr_py_tests})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME Python.${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(Python.${name} PROPERTIES TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;DDMR_EXE=$<TARGET_FILE:ddmr>;MPLBACKEND=Agg")
  endforeach()
endif()
