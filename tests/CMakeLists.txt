include(GoogleTest)
add_executable(anemone_tests
  field_test.cpp
  track_test.cpp
  solver_test.cpp
  world_test.cpp
  scene_test.cpp
  cli_test.cpp
  output_safety_test.cpp
  robustness_test.cpp
  model_test.cpp
  skin_test.cpp
  collision_test.cpp
  culling_test.cpp
  precision_test.cpp
  packing_test.cpp
  regression_test.cpp
  hostile_input_test.cpp
  state_test.cpp
  beam_test.cpp
  marine_snow_test.cpp
  seabed_test.cpp
  canopy_test.cpp
)
target_link_libraries(anemone_tests PRIVATE anemone::anemone anemone::scene GTest::gtest_main fmt::fmt)
target_compile_definitions(anemone_tests PRIVATE
  ANEMONE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ANEMONE_CLI="$<TARGET_FILE:anemone_cli>")
add_dependencies(anemone_tests anemone_cli)
# precision_test.cpp and packing_test.cpp check internals (the float cosine, the packing).
target_include_directories(anemone_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
anemone_strict_warnings(anemone_tests)
gtest_discover_tests(anemone_tests DISCOVERY_TIMEOUT 60)

# The renderer and the commands that show or export a scene: offscreen GL (EGL surfaceless),
# ffmpeg/ffprobe, the Khronos glTF validator (npm ci --prefix tools/gltf) and Xvfb.
if(ANEMONE_BUILD_RENDER)
  add_executable(anemone_render_tests render_test.cpp render_cli_test.cpp render_output_test.cpp)
  target_link_libraries(anemone_render_tests PRIVATE anemone::render anemone::scene
    GTest::gtest_main fmt::fmt PkgConfig::STB TinyGLTF::TinyGLTF)
  target_include_directories(anemone_render_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(anemone_render_tests PRIVATE
    ANEMONE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ANEMONE_CLI="$<TARGET_FILE:anemone_cli>")
  add_dependencies(anemone_render_tests anemone_cli)
  anemone_strict_warnings(anemone_render_tests)
  set(render_test_environment "")
  if(ANEMONE_SANITIZE)
    # Mesa's llvmpipe keeps a few hundred bytes of its JIT state until exit, in code LeakSanitizer
    # cannot symbolise; leak checks stay on everywhere else, and ASan's memory checks stay on here.
    set(render_test_environment ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
  gtest_discover_tests(anemone_render_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 ${render_test_environment})
  # three.js in headless Chromium (npm ci --prefix tools/gltf/three; Debian's chromium), when
  # both are there: the release preset in scripts/test has them.
  find_program(CHROMIUM_EXECUTABLE chromium)
  find_program(NODE_EXECUTABLE node)
  if(CHROMIUM_EXECUTABLE AND NODE_EXECUTABLE AND NOT ANEMONE_SANITIZE)
    add_test(NAME three_gltf
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/three/run.sh $<TARGET_FILE:anemone_cli>
              ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/three)
    set_tests_properties(three_gltf PROPERTIES TIMEOUT 300)
  endif()
  # The figures docs/images shows, rendered headless as scripts/figures renders them (ffmpeg
  # decodes them), and compared with those copies.
  if(NOT ANEMONE_SANITIZE)
    add_test(NAME figures
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/figures/run.sh $<TARGET_FILE:anemone_cli>
              ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/figures)
    set_tests_properties(figures PROPERTIES TIMEOUT 300)
  endif()
endif()

# The flow as OpenVDB, read back by OpenVDB (export-field).
if(ANEMONE_BUILD_VDB)
  add_executable(anemone_vdb_tests vdb_test.cpp)
  target_link_libraries(anemone_vdb_tests PRIVATE anemone::anemone OpenVDB::openvdb
    GTest::gtest_main fmt::fmt)
  target_compile_definitions(anemone_vdb_tests PRIVATE
    ANEMONE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ANEMONE_CLI="$<TARGET_FILE:anemone_cli>")
  add_dependencies(anemone_vdb_tests anemone_cli)
  anemone_strict_warnings(anemone_vdb_tests)
  gtest_discover_tests(anemone_vdb_tests DISCOVERY_TIMEOUT 60)
endif()

# The hostile generator (tests/hostile/hostile.py): random hostile scenes, imports and command
# lines against the real program, with a fixed seed so that a finding fails the same way every
# time; open-ended runs by hand with --seconds. Debian's Python, standard library only.
find_program(DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
if(ANEMONE_SANITIZE)
  set(hostile_arguments --sanitized --cases 80)
else()
  set(hostile_arguments --cases 200)
  # The Python module's cases too (the sanitized module would need the sanitizer preloaded).
  if(ANEMONE_BUILD_PYTHON)
    list(APPEND hostile_arguments --python-path ${PROJECT_BINARY_DIR}/python)
  endif()
endif()
add_test(NAME hostile_inputs
  COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/hostile/hostile.py
          --cli $<TARGET_FILE:anemone_cli> --seed 1 ${hostile_arguments})
set_tests_properties(hostile_inputs PROPERTIES TIMEOUT 900)

# A tiny consumer built against an installed copy: find_package(anemone CONFIG) must work.
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
          -DGENERATOR=${CMAKE_GENERATOR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)
