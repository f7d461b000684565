# The Blender add-on (docs/blender.md): pure Python on top of the module. `cmake --install`
# puts it where Debian's Blender looks for add-ons; its tests run Blender headless.
if(CMAKE_INSTALL_PREFIX MATCHES "^/usr(/local)?$")
  set(default_addon_dir /usr/share/blender/scripts/addons)
else()
  set(default_addon_dir ${CMAKE_INSTALL_DATADIR}/blender/scripts/addons)
endif()
set(ANEMONE_BLENDER_ADDON_DIR ${default_addon_dir} CACHE STRING
  "Where `cmake --install` puts the Blender add-on (absolute, or relative to the prefix)")
install(DIRECTORY anemone_blender DESTINATION ${ANEMONE_BLENDER_ADDON_DIR} COMPONENT python
  PATTERN __pycache__ EXCLUDE)

find_program(BLENDER_EXECUTABLE blender)
if(ANEMONE_BUILD_TESTS AND BLENDER_EXECUTABLE)
  add_test(NAME blender_addon
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(blender_addon PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ANEMONE_CLI=$<TARGET_FILE:anemone_cli>;ANEMONE_SOURCE_DIR=${PROJECT_SOURCE_DIR};ANEMONE_BLENDER=${BLENDER_EXECUTABLE}")
endif()
