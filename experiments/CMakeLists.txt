# The `hinfcon` command-line program: one cmd_*.cpp per subcommand, registered in main.cpp;
# reproduce/ holds the experiments of `hinfcon reproduce` (one exp_*.cpp per claim).
# The sources both programs link (hinfcon and hinfcon-mpi below), compiled once: none of them
# depends on HINFCON_CAMPAIGN_MPI (only cmd_campaign.cpp does, and each program compiles its own).
add_library(hinfcon_cli_common OBJECT campaign/evaluate_point.cpp common_options.cpp
            run_summary.cpp)
target_link_libraries(hinfcon_cli_common PUBLIC hinfcon::hinfcon hinfcon::analysis CLI11::CLI11
                      nlohmann_json::nlohmann_json hinfcon_warnings)
target_include_directories(hinfcon_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(hinfcon_cli
  main.cpp
  cmd_campaign.cpp
  cmd_check.cpp
  cmd_check_hji.cpp
  cmd_fit.cpp
  cmd_gain.cpp
  cmd_hinf_norm.cpp
  cmd_inspect.cpp
  cmd_reproduce.cpp
  cmd_simulate.cpp
  cmd_worstcase.cpp
  progress.cpp
  reproduce/exp_campaign.cpp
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
target_link_libraries(hinfcon_cli PRIVATE hinfcon_cli_common hinfcon::hinfcon hinfcon::analysis
                      hinfcon::reports CLI11::CLI11 nlohmann_json::nlohmann_json hinfcon_warnings)
target_include_directories(hinfcon_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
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

# hinfcon-mpi: `hinfcon campaign` on MPI ranks (campaign/mpi_executor.cpp), built when CMake finds
# MPI; the plain build never needs it.
option(HINFCON_WITH_MPI "Build hinfcon-mpi (campaigns on MPI ranks) when MPI is found" ON)
if(HINFCON_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
if(HINFCON_WITH_MPI AND MPI_CXX_FOUND)
  add_executable(hinfcon_mpi campaign/mpi_main.cpp campaign/mpi_executor.cpp cmd_campaign.cpp)
  set_target_properties(hinfcon_mpi PROPERTIES OUTPUT_NAME hinfcon-mpi
                        RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  target_include_directories(hinfcon_mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(hinfcon_mpi PRIVATE HINFCON_CAMPAIGN_MPI)
  target_link_libraries(hinfcon_mpi PRIVATE hinfcon_cli_common hinfcon::hinfcon hinfcon::analysis
                        CLI11::CLI11 nlohmann_json::nlohmann_json MPI::MPI_CXX hinfcon_warnings)
  message(STATUS "hinfcon: MPI ${MPI_CXX_VERSION} found; building hinfcon-mpi")
else()
  message(STATUS "hinfcon: no MPI (or HINFCON_WITH_MPI=OFF); hinfcon-mpi not built")
endif()
