add_executable(anemone_cli
  main.cpp
  common.cpp
  outputs.cpp
  check.cpp
  field.cpp
  simulate.cpp
  bench.cpp
)
set_target_properties(anemone_cli PROPERTIES OUTPUT_NAME anemone)
# io/replace_file.hpp: the one place that writes a file in full or not at all.
target_include_directories(anemone_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(anemone_cli PRIVATE anemone::anemone anemone::scene anemone_io CLI11::CLI11 fmt::fmt)
if(ANEMONE_BUILD_RENDER)
  target_sources(anemone_cli PRIVATE view_common.cpp render.cpp view.cpp export.cpp)
  target_compile_definitions(anemone_cli PRIVATE ANEMONE_HAVE_RENDER)
  target_include_directories(anemone_cli PRIVATE /usr/include/imgui/backends)
  target_link_libraries(anemone_cli PRIVATE anemone::render PkgConfig::IMGUI glfw OpenGL::GL
                                            PkgConfig::EPOXY ${CMAKE_DL_LIBS})
endif()
if(ANEMONE_BUILD_VDB)
  target_sources(anemone_cli PRIVATE export_field.cpp)
  target_compile_definitions(anemone_cli PRIVATE ANEMONE_HAVE_VDB)
  target_link_libraries(anemone_cli PRIVATE anemone::vdb)
endif()
anemone_strict_warnings(anemone_cli)
install(TARGETS anemone_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
