# libhinfcon_analysis: HJI checks, gains, worst-case search, fits, theorem conditions. Depends on lib/.
file(GLOB_RECURSE HINFCON_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(HINFCON_ANALYSIS_SOURCES)
  add_library(hinfcon_analysis ${HINFCON_ANALYSIS_SOURCES})
else()
  add_library(hinfcon_analysis INTERFACE)
endif()
add_library(hinfcon::analysis ALIAS hinfcon_analysis)
if(HINFCON_ANALYSIS_SOURCES)
  target_include_directories(hinfcon_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(hinfcon_analysis PUBLIC hinfcon::hinfcon NLopt::nlopt PRIVATE hinfcon_warnings)
  # fit/report.cpp: JSON, and figures through gnuplot-iostream.
  target_link_libraries(hinfcon_analysis PRIVATE nlohmann_json::nlohmann_json Boost::iostreams
                        Boost::filesystem)
  target_compile_definitions(hinfcon_analysis PRIVATE HINFCON_GNUPLOT="${GNUPLOT_EXECUTABLE}")
  # gain/linear_system.cpp: linear-system files (TOML).
  target_link_libraries(hinfcon_analysis PRIVATE tomlplusplus::tomlplusplus)
  # conditions/expression_constraint.cpp: user constraints parsed and differentiated by GiNaC.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(GINAC REQUIRED IMPORTED_TARGET ginac)
  target_link_libraries(hinfcon_analysis PRIVATE PkgConfig::GINAC)
  # hji/*.cpp: Boost.Interval needs the FPU's directed rounding honoured (TOOLCHAIN.md).
  file(GLOB HINFCON_HJI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/hji/*.cpp)
  set_source_files_properties(${HINFCON_HJI_SOURCES} PROPERTIES
                              COMPILE_OPTIONS "-frounding-math;-fno-builtin-sqrt")
else()
  target_include_directories(hinfcon_analysis INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(hinfcon_analysis INTERFACE hinfcon::hinfcon)
endif()
