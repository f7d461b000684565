# libFuzzer targets (clang, ASan + UBSan): the scene parser, the skeleton importers, and the
# readers behind Python's read_simulation and read_bake.
foreach(fuzzer scene_fuzzer import_fuzzer bake_fuzzer)
  add_executable(${fuzzer} ${fuzzer}.cpp)
  target_link_libraries(${fuzzer} PRIVATE anemone::scene)
  target_include_directories(${fuzzer} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${fuzzer} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer,address,undefined)
  anemone_strict_warnings(${fuzzer})
endforeach()
