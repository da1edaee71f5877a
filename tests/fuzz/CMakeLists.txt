# libFuzzer targets (clang only: configure with -DHINFCON_FUZZ=ON, which needs CMAKE_CXX_COMPILER
# clang++ and turns on HINFCON_SANITIZE; README "Sanitizers and fuzzing"). Each target is also a
# CTest test, fuzz.<name>: a short run of kFuzzRuns executions from its seed corpus
# (tests/fuzz/corpus/<name>/, never written to: run_fuzzer.sh gives libFuzzer a scratch corpus).
set(HINFCON_FUZZ_RUNS 2000 CACHE STRING "Executions per fuzz target in the CTest runs")
set(HINFCON_FUZZ_TARGETS scenario expression linear_system fit_csv)
foreach(name IN LISTS HINFCON_FUZZ_TARGETS)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE hinfcon::hinfcon hinfcon::analysis hinfcon_warnings)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set(dict "")
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict)
    set(dict -dict=${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict)
  endif()
  add_test(NAME fuzz.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${name}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_BINARY_DIR}/${name}
                   -runs=${HINFCON_FUZZ_RUNS} -seed=1 ${dict})
  set_tests_properties(fuzz.${name} PROPERTIES ENVIRONMENT "${HINFCON_SANITIZER_ENV}")
  hinfcon_test_needs(fuzz.${name} fuzz_${name})
endforeach()
# fuzz_expression compares the parser with GiNaC's own (analysis/src/conditions/expression_parser.h).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GINAC REQUIRED IMPORTED_TARGET ginac)
target_include_directories(fuzz_expression PRIVATE ${PROJECT_SOURCE_DIR}/analysis/src)
target_link_libraries(fuzz_expression PRIVATE PkgConfig::GINAC)
