# libhinfcon_analysis: HJI checks, gains, worst-case search, fits, theorem conditions. Depends on lib/.
# One folder per concept under src/ and include/hinfcon/analysis/; a new source is added here.
set(HINFCON_HJI_SOURCES
  src/hji/hji_check.cpp
  src/hji/law.cpp
  src/hji/problem.cpp
  src/hji/report.cpp
  src/hji/terms_box.cpp
  src/hji/terms_point.cpp
  src/hji/terms_wide.cpp)
add_library(hinfcon_analysis
  src/campaign/campaign.cpp
  src/campaign/executor.cpp
  src/campaign/journal.cpp
  src/campaign/outputs.cpp
  src/campaign/point_result.cpp
  src/campaign/run.cpp
  src/campaign/sampling.cpp
  src/campaign/scheduler_model.cpp
  src/conditions/consistent_condition3.cpp
  src/conditions/expression_constraint.cpp
  src/conditions/expression_parser.cpp
  src/conditions/manifold_trace.cpp
  src/conditions/report.cpp
  src/conditions/sampled_conditions.cpp
  src/conditions/symbolic_kinematics.cpp
  src/conditions/theorem_conditions.cpp
  src/figure/figure.cpp
  src/fit/backlash_fit.cpp
  src/fit/data.cpp
  src/fit/deadzone_fit.cpp
  src/fit/least_squares.cpp
  src/fit/report.cpp
  src/gain/closed_loop_gain.cpp
  src/gain/hinf_norm.cpp
  src/gain/linear_system.cpp
  src/inspect/inspect.cpp
  ${HINFCON_HJI_SOURCES}
  src/worstcase/closed_loop_response.cpp
  src/worstcase/disturbance_basis.cpp
  src/worstcase/disturbed_system.cpp
  src/worstcase/linear_response.cpp
  src/worstcase/report.cpp
  src/worstcase/search.cpp)
add_library(hinfcon::analysis ALIAS hinfcon_analysis)
target_include_directories(hinfcon_analysis PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(hinfcon_analysis PUBLIC hinfcon::hinfcon NLopt::nlopt
                      PRIVATE $<BUILD_INTERFACE:hinfcon_warnings>)
# fit/report.cpp: JSON, and figures through gnuplot-iostream.
target_link_libraries(hinfcon_analysis PRIVATE nlohmann_json::nlohmann_json Boost::iostreams
                      Boost::filesystem)
target_compile_definitions(hinfcon_analysis PRIVATE HINFCON_GNUPLOT="${GNUPLOT_EXECUTABLE}")
# gain/linear_system.cpp: linear-system files (TOML, through common/toml_reader.h).
target_link_libraries(hinfcon_analysis PRIVATE tomlplusplus::tomlplusplus)
# conditions/expression_constraint.cpp: user constraints parsed and differentiated by GiNaC.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GINAC REQUIRED IMPORTED_TARGET ginac)
target_link_libraries(hinfcon_analysis PRIVATE PkgConfig::GINAC)
# hji/*.cpp: Boost.Interval needs the FPU's directed rounding honoured (TOOLCHAIN.md).
# A general arm's regressor on Dual<Interval, kWideDirs> (hji_law.h) is a 70×7 Eigen matrix of
# 40-interval duals, 314 kB on the stack: above Eigen's default limit of 128 kB.
set_source_files_properties(${HINFCON_HJI_SOURCES} PROPERTIES
                            COMPILE_OPTIONS "-frounding-math;-fno-builtin-sqrt"
                            COMPILE_DEFINITIONS "EIGEN_STACK_ALLOCATION_LIMIT=524288")
