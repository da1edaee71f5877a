# One Boost.Test executable per tests/<concept>/test_<name>.cpp, registered with CTest as
# <concept>.<name>. Shared helpers live in tests/common.
file(GLOB_RECURSE HINFCON_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
foreach(src ${HINFCON_TEST_SOURCES})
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
endforeach()

# The Orocos KDL cross-check of the serial-chain dynamics (KDL is used by this test only).
if(TARGET test_robot_kdl_crosscheck)
  find_package(orocos_kdl REQUIRED)
  target_include_directories(test_robot_kdl_crosscheck SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(test_robot_kdl_crosscheck PRIVATE ${orocos_kdl_LIBRARIES})
endif()

# The IDAS (DAE) cross-check of the simulator links IDAS itself (the library uses CVODES only).
if(TARGET test_sim_dae_crosscheck)
  target_link_libraries(test_sim_dae_crosscheck PRIVATE SUNDIALS::idas)
endif()

# Google Benchmark programs (run by hand, not registered with CTest).
if(HINFCON_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_robot bench/bench_robot.cpp)
  target_link_libraries(bench_robot PRIVATE hinfcon::hinfcon benchmark::benchmark hinfcon_warnings)
endif()

# The reference runs go through the command line (summary.json, read with nlohmann_json).
if(TARGET test_regression_reference_runs)
  target_link_libraries(test_regression_reference_runs PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(test_regression_reference_runs hinfcon_cli)
endif()

# The TOML reader's test parses TOML itself.
if(TARGET test_scenario_toml_reader)
  target_link_libraries(test_scenario_toml_reader PRIVATE tomlplusplus::tomlplusplus)
endif()
