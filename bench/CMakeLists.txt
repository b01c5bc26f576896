# Benchmarks: built by default, run by hand (docs/benchmarks.md); never timed in unit tests.
add_executable(bench_contacts bench_contacts.cc)
target_link_libraries(bench_contacts PRIVATE cfverify::contact cfverify::geometry fcl
                                             benchmark::benchmark)
target_compile_definitions(bench_contacts PRIVATE CFVERIFY_DATA_DIR="${CFVERIFY_DATA_DIR}")
