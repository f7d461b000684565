add_executable(anemone_bench bench_solver.cpp)
target_link_libraries(anemone_bench PRIVATE anemone::anemone benchmark::benchmark)
anemone_strict_warnings(anemone_bench)
