cmake_minimum_required(VERSION 3.25)
project(anemone VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Real-time fiber animation in a field of key-framed singularities (Aliaga & Larboulette 2009)")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# A plain `cmake -B build` is a Release build: the library is only ever slow by mistake.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Debug, Release, RelWithDebInfo or MinSizeRel" FORCE)
endif()

option(ANEMONE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ANEMONE_BUILD_APPS "Build the anemone command-line program" ON)
option(ANEMONE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(ANEMONE_BUILD_EXAMPLES "Build the examples" ON)
# Not needed for speed: the solver's kernels are built for AVX2 and AVX-512 as well and picked at
# run time (docs/performance.md#runtime-dispatch). It is there to compare against.
option(ANEMONE_NATIVE "Compile for the build machine's instruction set (-march=native)" OFF)
option(ANEMONE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ANEMONE_BUILD_RENDER "Build the OpenGL renderer, render/view/export commands" ON)
option(ANEMONE_BUILD_VDB "Build the OpenVDB export of the flow (libopenvdb-dev; export-field)" ON)
option(ANEMONE_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)
option(ANEMONE_BUILD_PYTHON "Build the Python module (when Debian's python3 and pybind11 are found)" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(GNUInstallDirs)
include(cmake/warnings.cmake)

if(EMSCRIPTEN)
  # The WebAssembly build (web/, the `web` preset): the core and the scene layer only, with the
  # same libraries taken from Debian's headers.
  foreach(option TESTS APPS BENCH EXAMPLES RENDER VDB FUZZERS PYTHON)
    set(ANEMONE_BUILD_${option} OFF)
  endforeach()
  include(web/dependencies.cmake)
else()
  find_package(glm CONFIG REQUIRED)
  find_package(TBB 2021 CONFIG REQUIRED)
  find_package(tomlplusplus CONFIG REQUIRED)
  find_package(fmt 9 CONFIG REQUIRED)
  find_package(tinyobjloader CONFIG REQUIRED)
  find_package(TinyGLTF 2.7 CONFIG REQUIRED)
endif()
if(ANEMONE_BUILD_RENDER)
  find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
  find_package(glfw3 3.3 CONFIG REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
endif()
if(ANEMONE_BUILD_VDB)
  include(cmake/openvdb.cmake)
endif()

add_subdirectory(src)
if(ANEMONE_BUILD_APPS)
  find_package(CLI11 2.1 CONFIG REQUIRED)
  add_subdirectory(apps)
endif()
if(ANEMONE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(ANEMONE_BUILD_BENCH)
  find_package(benchmark 1.7 CONFIG REQUIRED)
  add_subdirectory(bench)
endif()
if(ANEMONE_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(ANEMONE_BUILD_TESTS)
  enable_testing()
  find_package(GTest 1.12 CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(EMSCRIPTEN)
  add_subdirectory(web)
endif()
if(ANEMONE_BUILD_PYTHON)
  # Debian's interpreter, which sees Debian's numpy and pytest (and which Blender uses), not
  # whichever python3 comes first on the PATH.
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 CONFIG)
  if(Python3_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
    add_subdirectory(blender)
  else()
    message(STATUS "anemone: no Python module (needs python3-dev and pybind11-dev)")
  endif()
endif()

# Package config so that find_package(anemone CONFIG) works from an installed prefix.
include(CMakePackageConfigHelpers)
install(DIRECTORY include/anemone DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT anemoneTargets NAMESPACE anemone:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/anemone)
configure_package_config_file(cmake/anemoneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/anemoneConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/anemone)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/anemoneConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/anemoneConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/anemoneConfigVersion.cmake
              cmake/openvdb.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/anemone)
