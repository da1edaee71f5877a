# The `hinfcon` command-line program: one cmd_*.cpp per subcommand, registered in main.cpp;
# reproduce/ holds the experiments of `hinfcon reproduce` (one exp_*.cpp per claim).
file(GLOB HINFCON_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/reproduce/*.cpp)
add_executable(hinfcon_cli ${HINFCON_CLI_SOURCES})
set_target_properties(hinfcon_cli PROPERTIES OUTPUT_NAME hinfcon
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(hinfcon_cli PRIVATE hinfcon::hinfcon hinfcon::analysis hinfcon::reports
                      CLI11::CLI11 nlohmann_json::nlohmann_json hinfcon_warnings)
# reproduce/runs.cpp: scenario variants are edited as TOML tables.
target_link_libraries(hinfcon_cli PRIVATE tomlplusplus::tomlplusplus)
# hinfcon bench runs Google Benchmark in-process and prints the build type.
find_package(benchmark REQUIRED)
target_link_libraries(hinfcon_cli PRIVATE benchmark::benchmark)
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/cmd_bench.cpp APPEND PROPERTY
             COMPILE_DEFINITIONS HINFCON_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
                                 HINFCON_SUNDIALS="${HINFCON_SUNDIALS_DESCRIPTION}")
