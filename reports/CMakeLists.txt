# Report generation (tables, gnuplot figures). Generated reports are written elsewhere (--out).
add_library(hinfcon_reports
  src/answers.cpp
  src/claims.cpp
  src/residual.cpp
  src/report.cpp)
add_library(hinfcon::reports ALIAS hinfcon_reports)
target_include_directories(hinfcon_reports PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# figures through the shared gnuplot writer of the analysis library (analysis/figure.h)
target_link_libraries(hinfcon_reports PUBLIC hinfcon::hinfcon hinfcon::analysis Boost::iostreams
                      Boost::filesystem PRIVATE $<BUILD_INTERFACE:hinfcon_warnings>)
target_compile_definitions(hinfcon_reports PRIVATE HINFCON_GNUPLOT="${GNUPLOT_EXECUTABLE}")
