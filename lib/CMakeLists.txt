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
# URDF import of serial chains (src/robot/urdf_chain.cpp).
find_package(urdfdom REQUIRED)
target_link_libraries(hinfcon PRIVATE urdfdom::urdfdom_model)

# Built-in scenarios: every lib/scenarios/*.toml is embedded verbatim, selectable by file stem.
file(GLOB HINFCON_BUILTIN_SCENARIOS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.toml)
set(HINFCON_BUILTIN_ENTRIES "")
foreach(f ${HINFCON_BUILTIN_SCENARIOS})
  get_filename_component(stem ${f} NAME_WE)
  file(READ ${f} body)
  string(APPEND HINFCON_BUILTIN_ENTRIES "    {\"${stem}\", R\"hinfcon_toml(${body})hinfcon_toml\"},\n")
endforeach()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/scenario/builtin_scenarios.inc.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_scenarios.inc @ONLY)
target_include_directories(hinfcon PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${HINFCON_BUILTIN_SCENARIOS})
