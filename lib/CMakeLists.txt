# libhinfcon: models, actuators, controllers, simulation, scenarios.
# One folder per concept under src/ and include/hinfcon/; every .cpp found there is part of the library.
file(GLOB_RECURSE HINFCON_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hinfcon ${HINFCON_LIB_SOURCES})
add_library(hinfcon::hinfcon ALIAS hinfcon)
target_include_directories(hinfcon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(hinfcon PUBLIC HINFCON_VERSION="${PROJECT_VERSION}")
target_link_libraries(hinfcon
  PUBLIC Eigen3::Eigen Ceres::ceres
  PRIVATE hinfcon_warnings SUNDIALS::cvodes tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
