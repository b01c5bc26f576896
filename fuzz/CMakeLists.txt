# Fuzz targets (docs/reliability.md). With CFVERIFY_FUZZ=ON (Clang) each target is also built as a
# libFuzzer program fuzz_NAME (scripts/fuzz.sh runs them). In every build a replay program runs
# each target on the inputs under regressions/NAME/, which a fuzz run once crashed on, so that
# the normal test suite keeps them fixed.
set(fuzz_targets mesh urdf scenario graph)
set(fuzz_deps_mesh cfverify::geometry cfverify::common)
set(fuzz_deps_urdf cfverify::robot cfverify::common)
set(fuzz_deps_scenario cfverify::scenario cfverify::common)
set(fuzz_deps_graph cfverify::graph cfverify::contact cfverify::geometry cfverify::common)

foreach(name IN LISTS fuzz_targets)
  if(CFVERIFY_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cc)
    target_link_libraries(fuzz_${name} PRIVATE ${fuzz_deps_${name}})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
  if(CFVERIFY_BUILD_TESTS)
    add_executable(replay_${name} fuzz_${name}.cc replay_main.cc)
    target_link_libraries(replay_${name} PRIVATE ${fuzz_deps_${name}})
    file(GLOB regressions CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}/*)
    list(FILTER regressions EXCLUDE REGEX "README")
    if(regressions)
      add_test(NAME fuzz_regressions_${name} COMMAND replay_${name} ${regressions})
      set_tests_properties(fuzz_regressions_${name} PROPERTIES TIMEOUT 120)
    endif()
  endif()
endforeach()
