# Benchmarks: built by default, run by hand (docs/benchmarks.md); never timed in unit tests.
add_executable(bench_contacts bench_contacts.cc)
target_link_libraries(bench_contacts PRIVATE cfverify::contact cfverify::geometry fcl
                                             benchmark::benchmark)
target_link_libraries(bench_contacts PRIVATE cfverify::data_dir)
add_executable(count_contact_queries count_contact_queries.cc)
target_link_libraries(count_contact_queries PRIVATE cfverify::contact cfverify::geometry)
target_link_libraries(count_contact_queries PRIVATE cfverify::data_dir)

add_executable(bench_robot bench_robot.cc)
target_link_libraries(bench_robot PRIVATE cfverify::robot cfverify::geometry benchmark::benchmark
                                          ${orocos_kdl_LIBRARIES} fcl)
target_include_directories(bench_robot SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(bench_robot PRIVATE cfverify::data_dir)

add_executable(bench_control bench_control.cc)
target_link_libraries(bench_control PRIVATE cfverify::control benchmark::benchmark)
target_link_libraries(bench_control PRIVATE cfverify::data_dir)

add_executable(bench_verify bench_verify.cc)
target_link_libraries(bench_verify PRIVATE cfverify::verify cfverify::scenario cfverify::graph
                                           benchmark::benchmark)
target_link_libraries(bench_verify PRIVATE cfverify::data_dir)

add_executable(bench_graph bench_graph.cc)
target_link_libraries(bench_graph PRIVATE cfverify::generation cfverify::control benchmark::benchmark)
target_link_libraries(bench_graph PRIVATE cfverify::data_dir)

add_executable(bench_plan bench_plan.cc)
target_link_libraries(bench_plan PRIVATE cfverify::plan cfverify::verify benchmark::benchmark)
target_link_libraries(bench_plan PRIVATE cfverify::data_dir)

add_executable(bench_scale bench_scale.cc)
target_link_libraries(bench_scale PRIVATE cfverify::verify cfverify::scenario cfverify::generation
                                          benchmark::benchmark)
target_link_libraries(bench_scale PRIVATE cfverify::data_dir)
