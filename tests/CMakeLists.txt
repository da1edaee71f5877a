# The programs each test runs, for the target hinfcon_selected_tests: every test's programs except
# those of the tests HINFCON_TEST_SKIP (a CTest regular expression, as for ctest -E) matches, so
# that a build which runs only some of the tests builds only what they need; .ci/sanitize builds
# it with nothing skipped (every test's programs, no benchmarks).
set(HINFCON_TEST_SKIP "" CACHE STRING
    "Tests (regular expression, as for ctest -E) whose programs hinfcon_selected_tests leaves out")
add_custom_target(hinfcon_selected_tests)
function(hinfcon_test_needs test)
  if(NOT HINFCON_TEST_SKIP STREQUAL "" AND test MATCHES "${HINFCON_TEST_SKIP}")
    return()
  endif()
  add_dependencies(hinfcon_selected_tests ${ARGN})
endfunction()

# One Boost.Test executable per tests/<concept>/test_<name>.cpp, registered with CTest as
# <concept>.<name>. Shared helpers live in tests/common. A new test file is added to the list.
function(hinfcon_add_test src)
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(concept ${dir} NAME)
  string(REGEX REPLACE "^test_" "" short ${name})
  set(target test_${concept}_${short})
  add_executable(${target} ${src})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE hinfcon::hinfcon hinfcon::analysis hinfcon::reports
                        Boost::unit_test_framework hinfcon_warnings)
  target_compile_definitions(${target} PRIVATE
    HINFCON_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HINFCON_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${concept}.${short} COMMAND ${target})
  hinfcon_test_needs(${concept}.${short} ${target})
endfunction()

set(HINFCON_TEST_SOURCES
  actuator/test_backlash.cpp
  actuator/test_deadzone.cpp
  actuator/test_projection.cpp
  campaign/test_campaign.cpp
  cli/test_bad_inputs.cpp
  conditions/test_conditions.cpp
  conditions/test_consistent_condition3.cpp
  conditions/test_sampled_conditions.cpp
  constraint/test_constraint.cpp
  constraint/test_spatial_surfaces.cpp
  control/test_controllers.cpp
  control/test_exogenous.cpp
  control/test_physical_consistency.cpp
  control/test_two_constraints.cpp
  fit/test_fit.cpp
  gain/test_channels.cpp
  gain/test_hinf_norm.cpp
  inspect/test_inspect.cpp
  hji/test_hji.cpp
  hji/test_hji_chain.cpp
  io/test_output_dir.cpp
  regression/test_reference_runs.cpp
  reproduce/test_reproduce.cpp
  robot/test_base_parameters.cpp
  robot/test_kdl_crosscheck.cpp
  robot/test_planar2.cpp
  robot/test_serial_chain.cpp
  robot/test_urdf.cpp
  scenario/test_desired.cpp
  scenario/test_puma560_plane.cpp
  scenario/test_scenario_chain.cpp
  scenario/test_scenario_file.cpp
  scenario/test_toml_reader.cpp
  shape/test_check.cpp
  sim/test_dae_crosscheck.cpp
  sim/test_force_loop.cpp
  sim/test_input_jumps.cpp
  sim/test_integrators.cpp
  sim/test_no_alloc.cpp
  sim/test_root_count.cpp
  sim/test_simulator.cpp
  sim/test_step_extras.cpp
  sim/test_time_modes.cpp
  worstcase/test_closed_loop_search.cpp
  worstcase/test_worstcase.cpp)
foreach(src IN LISTS HINFCON_TEST_SOURCES)
  hinfcon_add_test(${src})
endforeach()

# The Orocos KDL cross-check of the serial-chain dynamics (KDL is used by this test only).
find_package(orocos_kdl REQUIRED)
target_include_directories(test_robot_kdl_crosscheck SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(test_robot_kdl_crosscheck PRIVATE ${orocos_kdl_LIBRARIES})

# The IDAS (DAE) cross-check of the simulator links IDAS itself (the library uses CVODES only).
target_link_libraries(test_sim_dae_crosscheck PRIVATE SUNDIALS::idas)

# Google Benchmark programs (run by hand, not registered with CTest).
if(HINFCON_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_robot bench/bench_robot.cpp)
  target_link_libraries(bench_robot PRIVATE hinfcon::hinfcon benchmark::benchmark hinfcon_warnings)
endif()

# The reference runs go through the command line (summary.json, read with nlohmann_json).
target_link_libraries(test_regression_reference_runs PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_regression_reference_runs hinfcon_cli)

# The bad-input suite spawns the command line (tests/cli/bad_inputs.txt holds its rows).
add_dependencies(test_cli_bad_inputs hinfcon_cli)
# The quick reproduction runs `hinfcon reproduce --quick`.
add_dependencies(test_reproduce_reproduce hinfcon_cli)

# The shape rules of issue 14 on the sources (tests/shape/allowlist.txt lists the exceptions).
target_sources(test_shape_check PRIVATE shape/shape_rules.cpp)

# The TOML reader's test parses TOML itself.
target_link_libraries(test_scenario_toml_reader PRIVATE tomlplusplus::tomlplusplus)

# Campaign executors (issue 19): threads against threads, MPI ranks against threads (where
# hinfcon-mpi is built and mpiexec found), and a campaign killed mid-way and restarted.
set(HINFCON_CAMPAIGN_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/campaign/check_campaign.sh)
set(HINFCON_SMALL_CAMPAIGN ${CMAKE_CURRENT_SOURCE_DIR}/campaign/small-existence.toml)
add_test(NAME campaign.threads COMMAND bash ${HINFCON_CAMPAIGN_CHECK} threads
         $<TARGET_FILE:hinfcon_cli> ${HINFCON_SMALL_CAMPAIGN} ${CMAKE_CURRENT_BINARY_DIR}/campaign-threads)
add_test(NAME campaign.restart COMMAND bash ${HINFCON_CAMPAIGN_CHECK} restart
         $<TARGET_FILE:hinfcon_cli> ${HINFCON_SMALL_CAMPAIGN} ${CMAKE_CURRENT_BINARY_DIR}/campaign-restart)
if(TARGET hinfcon_mpi AND MPIEXEC_EXECUTABLE)
  add_test(NAME campaign.mpi COMMAND bash ${HINFCON_CAMPAIGN_CHECK} mpi
           $<TARGET_FILE:hinfcon_cli> ${HINFCON_SMALL_CAMPAIGN} ${CMAKE_CURRENT_BINARY_DIR}/campaign-mpi
           $<TARGET_FILE:hinfcon_mpi> ${MPIEXEC_EXECUTABLE})
  hinfcon_test_needs(campaign.mpi hinfcon_cli hinfcon_mpi)
endif()
hinfcon_test_needs(campaign.threads hinfcon_cli)
hinfcon_test_needs(campaign.restart hinfcon_cli)

# Every test that runs the `hinfcon` program (ctest -L cli selects them).
set(HINFCON_CLI_TESTS cli.bad_inputs regression.reference_runs reproduce.reproduce
    campaign.threads campaign.restart)
if(TEST campaign.mpi)
  list(APPEND HINFCON_CLI_TESTS campaign.mpi)
endif()
set_tests_properties(${HINFCON_CLI_TESTS} PROPERTIES LABELS cli)

# Under the sanitizers every test runs with the options of tests/sanitizers/: stop at the first
# report with a stack trace, and leave the leaks of third-party libraries out (lsan.supp). Every
# test runs its full cases there, as in the normal build.
if(HINFCON_SANITIZE)
  set(HINFCON_SANITIZER_ENV
      "ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:strict_string_checks=1"
      "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/sanitizers/lsan.supp:print_suppressions=0"
      "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  find_program(HINFCON_LLVM_SYMBOLIZER NAMES llvm-symbolizer llvm-symbolizer-14
               PATHS /usr/lib/llvm-14/bin)
  if(HINFCON_LLVM_SYMBOLIZER)  # file:line in the reports' stacks
    list(APPEND HINFCON_SANITIZER_ENV "ASAN_SYMBOLIZER_PATH=${HINFCON_LLVM_SYMBOLIZER}")
  endif()
  get_property(tests DIRECTORY PROPERTY TESTS)
  set_tests_properties(${tests} PROPERTIES ENVIRONMENT "${HINFCON_SANITIZER_ENV}")
  # The bad-input rows' wall-time limits are for the normal build: ASan slows the program down
  # several times, most of all at start-up (its shadow memory, the libraries' initialisers).
  set_tests_properties(cli.bad_inputs PROPERTIES ENVIRONMENT
                       "${HINFCON_SANITIZER_ENV};HINFCON_BAD_INPUT_TIME_SCALE=4")
  # Open MPI's components (mca_*.so) are dlopened and closed at MPI_Finalize, so their leaks would
  # have no module for lsan.supp to match: kept loaded, and unwound without frame pointers (Open
  # MPI has none), their stacks name Open MPI's files.
  if(TEST campaign.mpi)
    string(REPLACE "ASAN_OPTIONS=" "ASAN_OPTIONS=fast_unwind_on_malloc=0:" HINFCON_MPI_SANITIZER_ENV
           "${HINFCON_SANITIZER_ENV}")
    set_tests_properties(campaign.mpi PROPERTIES ENVIRONMENT
                         "${HINFCON_MPI_SANITIZER_ENV};OMPI_MCA_mca_base_component_disable_dlclose=1")
  endif()
endif()

# libFuzzer targets and their short CTest runs (a clang build with -DHINFCON_FUZZ=ON).
if(HINFCON_FUZZ)
  add_subdirectory(fuzz)
endif()
