add_executable(scene_fuzzer scene_fuzzer.cpp)
target_link_libraries(scene_fuzzer PRIVATE anemone::scene)
target_compile_options(scene_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(scene_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
