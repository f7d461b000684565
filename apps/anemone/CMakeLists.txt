add_executable(anemone_cli
  main.cpp
  common.cpp
  check.cpp
  field.cpp
  simulate.cpp
  bench.cpp
)
set_target_properties(anemone_cli PROPERTIES OUTPUT_NAME anemone)
target_link_libraries(anemone_cli PRIVATE anemone::anemone anemone::scene CLI11::CLI11 fmt::fmt)
anemone_strict_warnings(anemone_cli)
install(TARGETS anemone_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
