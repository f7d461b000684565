# The Python module `anemone` (docs/python.md): pybind11 from Debian, against Debian's
# /usr/bin/python3 (which Blender 3.4 shares). The package is laid out in the build folder as it
# is installed, so PYTHONPATH=<build>/python imports it without installing.
# NO_EXTRAS: no link-time optimisation (its serial-compilation note would be a build warning).
pybind11_add_module(anemone_python NO_EXTRAS module.cpp geometry.cpp files.cpp
  description.cpp)
set_target_properties(anemone_python PROPERTIES OUTPUT_NAME _anemone
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/anemone)
target_link_libraries(anemone_python PRIVATE anemone::anemone anemone::scene fmt::fmt)
anemone_strict_warnings(anemone_python)
foreach(file __init__.py __init__.pyi bake.py)
  configure_file(anemone/${file} ${CMAKE_CURRENT_BINARY_DIR}/anemone/${file} COPYONLY)
endforeach()
file(TOUCH ${CMAKE_CURRENT_BINARY_DIR}/anemone/py.typed)

# Where Debian's python3 looks: <prefix>/lib/python3.X/dist-packages.
set(ANEMONE_PYTHON_INSTALL_DIR
  "${CMAKE_INSTALL_LIBDIR}/python3.${Python3_VERSION_MINOR}/dist-packages/anemone"
  CACHE STRING "Where `cmake --install` puts the anemone package, relative to the prefix")
install(TARGETS anemone_python LIBRARY DESTINATION ${ANEMONE_PYTHON_INSTALL_DIR} COMPONENT python)
install(FILES anemone/__init__.py anemone/__init__.pyi anemone/bake.py
  ${CMAKE_CURRENT_BINARY_DIR}/anemone/py.typed
  DESTINATION ${ANEMONE_PYTHON_INSTALL_DIR} COMPONENT python)

if(ANEMONE_BUILD_TESTS)
  add_test(NAME python_module
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_module PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};ANEMONE_CLI=$<TARGET_FILE:anemone_cli>;ANEMONE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
