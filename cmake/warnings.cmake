# Our own targets build with warnings as errors; third-party headers are included as SYSTEM.
function(anemone_strict_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion -Werror)
  # Every warning is an error, in every preset: a build that prints one fails. Where GCC 12 is
  # known to be wrong (std::optional's payload as maybe-uninitialised, GCC bug 105562), the code
  # is written so that it does not warn (scene_loader.cpp), not the warning turned off.
  # Clang reports a lane loop it did not vectorise (sanitizer instrumentation prevents it); that is
  # a performance note, not an error.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    target_compile_options(${target} PRIVATE -Wno-pass-failed)
  endif()
endfunction()

# Flags every target of ours shares: instruction set and sanitizers.
add_library(anemone_build_flags INTERFACE)
if(ANEMONE_NATIVE)
  target_compile_options(anemone_build_flags INTERFACE -march=native)
endif()
if(EMSCRIPTEN)
  # WebAssembly's 128-bit SIMD: the lane loops vectorise as they do for SSE2 on x86-64. Off only
  # to measure what it brings (docs/web.md#speed).
  option(ANEMONE_WASM_SIMD "Build the WebAssembly module with 128-bit SIMD" ON)
  if(ANEMONE_WASM_SIMD)
    target_compile_options(anemone_build_flags INTERFACE -msimd128)
    target_link_options(anemone_build_flags INTERFACE -msimd128)
  endif()
  # Single-threaded: no oneTBB (src/core/parallel.hpp).
  target_compile_definitions(anemone_build_flags INTERFACE ANEMONE_SERIAL=1)
endif()
if(ANEMONE_BUILD_FUZZERS)
  # The libraries are instrumented for coverage; the fuzzer target adds the libFuzzer driver.
  target_compile_options(anemone_build_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined)
  target_link_options(anemone_build_flags INTERFACE -fsanitize=address,undefined)
endif()
if(ANEMONE_SANITIZE)
  target_compile_options(anemone_build_flags INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(anemone_build_flags INTERFACE -fsanitize=address,undefined)
endif()
install(TARGETS anemone_build_flags EXPORT anemoneTargets)
