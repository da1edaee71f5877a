# Report generation (tables, gnuplot figures). Generated reports are written elsewhere (--out).
file(GLOB_RECURSE HINFCON_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(HINFCON_REPORT_SOURCES)
  add_library(hinfcon_reports ${HINFCON_REPORT_SOURCES})
  target_include_directories(hinfcon_reports PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  # figures through the shared gnuplot writer of the analysis library (analysis/figure.h)
  target_link_libraries(hinfcon_reports PUBLIC hinfcon::hinfcon hinfcon::analysis Boost::iostreams
                        Boost::filesystem PRIVATE hinfcon_warnings)
  target_compile_definitions(hinfcon_reports PRIVATE HINFCON_GNUPLOT="${GNUPLOT_EXECUTABLE}")
else()
  add_library(hinfcon_reports INTERFACE)
endif()
add_library(hinfcon::reports ALIAS hinfcon_reports)
