# libhinfcon: models, actuators, plant, controllers and their time modes, simulation, scenarios.
# One folder per concept under src/ and include/hinfcon/ (README: Architecture).
add_library(hinfcon
  src/actuator/actuator.cpp
  src/actuator/backlash.cpp
  src/actuator/deadzone.cpp
  src/actuator/projection.cpp
  src/common/columns.cpp
  src/common/error.cpp
  src/common/interrupt.cpp
  src/common/io.cpp
  src/common/kinds.cpp
  src/common/limits.cpp
  src/common/toml_reader.cpp
  src/constraint/constraint.cpp
  src/constraint/reduced_model.cpp
  src/constraint/surfaces.cpp
  src/control/adaptive_law.cpp
  src/control/computed_torque.cpp
  src/control/exogenous.cpp
  src/control/factory.cpp
  src/control/sections.cpp
  src/control/signals.cpp
  src/modes/sampled.cpp
  src/modes/sensor.cpp
  src/plant/plant.cpp
  src/robot/base_parameters.cpp
  src/robot/builtin_robots.cpp
  src/robot/planar2.cpp
  src/robot/robot_model.cpp
  src/robot/serial_chain.cpp
  src/robot/urdf_chain.cpp
  src/scenario/build.cpp
  src/scenario/desired.cpp
  src/scenario/read_controller.cpp
  src/scenario/read_model.cpp
  src/scenario/read_numerics.cpp
  src/scenario/read_task.cpp
  src/scenario/scenario.cpp
  src/scenario/scenario_file.cpp
  src/scenario/validate.cpp
  src/sim/accounting.cpp
  src/sim/closed_loop.cpp
  src/sim/cvodes.cpp
  src/sim/erkstep.cpp
  src/sim/force_loop.cpp
  src/sim/integrator.cpp
  src/sim/loop_count.cpp
  src/sim/loop_enclosure.cpp
  src/sim/loop_jump.cpp
  src/sim/loop_roots.cpp
  src/sim/loop_scan.cpp
  src/sim/run.cpp
  src/sim/simulator.cpp
  src/sim/stop.cpp
  src/sim/trajectory.cpp
  src/sim/trajectory_io.cpp)
add_library(hinfcon::hinfcon ALIAS hinfcon)
target_include_directories(hinfcon PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_definitions(hinfcon PUBLIC HINFCON_VERSION="${PROJECT_VERSION}")
target_link_libraries(hinfcon
  PUBLIC Eigen3::Eigen Ceres::ceres
  PRIVATE $<BUILD_INTERFACE:hinfcon_warnings> SUNDIALS::cvodes SUNDIALS::arkode
          tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
# src/sim/loop_enclosure.cpp: Boost.Interval needs the FPU's directed rounding honoured
# (TOOLCHAIN.md); no other file of the library instantiates interval arithmetic.
target_link_libraries(hinfcon PRIVATE Boost::headers)
set_source_files_properties(src/sim/loop_enclosure.cpp PROPERTIES
                            COMPILE_OPTIONS "-frounding-math;-fno-builtin-sqrt")
# URDF import of serial chains (src/robot/urdf_chain.cpp).
find_package(urdfdom REQUIRED)
target_link_libraries(hinfcon PRIVATE urdfdom::urdfdom_model)

# Built-in scenarios: each file is embedded verbatim, selectable by its file stem.
set(HINFCON_BUILTIN_SCENARIOS
  ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/planar2-wall.toml
  ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/planar2-wall-vertical.toml
  ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/planar3-wall.toml
  ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/puma560-plane.toml)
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
