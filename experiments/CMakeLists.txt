# The `hinfcon` command-line program: one cmd_*.cpp per subcommand, registered in main.cpp;
# reproduce/ holds the experiments of `hinfcon reproduce` (one exp_*.cpp per claim).
add_executable(hinfcon_cli
  main.cpp
  cmd_check.cpp
  cmd_check_hji.cpp
  cmd_fit.cpp
  cmd_gain.cpp
  cmd_hinf_norm.cpp
  cmd_inspect.cpp
  cmd_reproduce.cpp
  cmd_simulate.cpp
  cmd_worstcase.cpp
  common_options.cpp
  progress.cpp
  run_summary.cpp
  reproduce/exp_compensation.cpp
  reproduce/exp_conditions.cpp
  reproduce/exp_dissipation.cpp
  reproduce/exp_force_loop.cpp
  reproduce/exp_gain_plots.cpp
  reproduce/exp_residual.cpp
  reproduce/exp_theorem1.cpp
  reproduce/exp_time_modes.cpp
  reproduce/exp_violation91.cpp
  reproduce/exp_worst_case.cpp
  reproduce/registry.cpp
  reproduce/runs.cpp
  reproduce/sweep.cpp)
set_target_properties(hinfcon_cli PROPERTIES OUTPUT_NAME hinfcon
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(hinfcon_cli PRIVATE hinfcon::hinfcon hinfcon::analysis hinfcon::reports
                      CLI11::CLI11 nlohmann_json::nlohmann_json hinfcon_warnings)
# reproduce/runs.cpp: scenario variants are edited as TOML tables.
target_link_libraries(hinfcon_cli PRIVATE tomlplusplus::tomlplusplus)
# hinfcon bench runs Google Benchmark in-process and prints the build type. Without benchmarks
# the command stays, and says that this build has none (cmd_bench_unavailable.cpp).
if(HINFCON_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  target_sources(hinfcon_cli PRIVATE cmd_bench.cpp)
  target_link_libraries(hinfcon_cli PRIVATE benchmark::benchmark)
  set_property(SOURCE cmd_bench.cpp APPEND PROPERTY
               COMPILE_DEFINITIONS HINFCON_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
                                   HINFCON_SUNDIALS="${HINFCON_SUNDIALS_DESCRIPTION}")
else()
  target_sources(hinfcon_cli PRIVATE cmd_bench_unavailable.cpp)
endif()
