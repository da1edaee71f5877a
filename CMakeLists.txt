cmake_minimum_required(VERSION 3.16)
project(hinfcon VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HINFCON_BUILD_TESTS "Build the Boost.Test suites" ON)
option(HINFCON_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(HINFCON_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
# libFuzzer targets (tests/fuzz), clang only; implies HINFCON_SANITIZE. The sanitizer build of CI
# (.ci/sanitize) is a clang build with both.
option(HINFCON_FUZZ "Build the libFuzzer targets (clang; implies HINFCON_SANITIZE)" OFF)
if(HINFCON_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HINFCON_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  set(HINFCON_SANITIZE ON CACHE BOOL "Build with address and undefined-behaviour sanitizers" FORCE)
endif()
option(HINFCON_EIGEN_NAN_INIT "Initialise Eigen matrices to NaN (debug aid)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# SUNDIALS: the -O3 build of cvodes, idas and arkode that .ci/build-sundials installs (static,
# from Debian's source package) when it is there, else Debian's libsundials-dev (which ships
# libsundials_arkode too), built without optimisation (shared/TOOLCHAIN.md). Only SUNDIALS::cvodes,
# SUNDIALS::idas and SUNDIALS::arkode are linked, all from one of the two, so no program holds two
# builds of a SUNDIALS library (the serial N_Vector the three solver libraries each contain is
# then one and the same code).
set(HINFCON_SUNDIALS_O3_PREFIX "${PROJECT_SOURCE_DIR}/.deps/sundials-6.4.1-O3" CACHE PATH
    "Install prefix of the -O3 SUNDIALS build (.ci/build-sundials); used when its stamp file exists")
if(HINFCON_SUNDIALS_O3_PREFIX AND EXISTS "${HINFCON_SUNDIALS_O3_PREFIX}/hinfcon-sundials.stamp")
  if(NOT EXISTS "${HINFCON_SUNDIALS_O3_PREFIX}/lib/libsundials_arkode.a")
    message(FATAL_ERROR "hinfcon: the -O3 SUNDIALS in ${HINFCON_SUNDIALS_O3_PREFIX} has no "
            "ARKODE (an older recipe of .ci/build-sundials): run .ci/build-sundials again")
  endif()
  set(SUNDIALS_DIR "${HINFCON_SUNDIALS_O3_PREFIX}/lib/cmake/sundials" CACHE PATH
      "The directory containing SUNDIALSConfig.cmake" FORCE)
  find_package(SUNDIALS 6.4.1 EXACT REQUIRED COMPONENTS cvodes idas arkode CONFIG NO_DEFAULT_PATH
               PATHS "${SUNDIALS_DIR}")
  set(HINFCON_SUNDIALS_KIND "-O3 build from .ci/build-sundials, static")
else()
  # A cached SUNDIALS_DIR into an -O3 build that is gone (or disabled) must not stick.
  if(SUNDIALS_DIR AND (NOT EXISTS "${SUNDIALS_DIR}/SUNDIALSConfig.cmake"
                       OR SUNDIALS_DIR MATCHES "/\\.deps/sundials-[^/]*-O3/"))
    unset(SUNDIALS_DIR CACHE)
  endif()
  find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvodes idas arkode)
  if(SUNDIALS_DIR MATCHES "^/usr/lib/")
    set(HINFCON_SUNDIALS_KIND "Debian's libsundials-dev, unoptimised (-O0); run .ci/build-sundials for the -O3 build")
  else()
    set(HINFCON_SUNDIALS_KIND "not the -O3 build of .ci/build-sundials")
  endif()
endif()
message(STATUS "hinfcon: SUNDIALS ${SUNDIALS_VERSION} from ${SUNDIALS_DIR} (${HINFCON_SUNDIALS_KIND})")
set(HINFCON_SUNDIALS_DESCRIPTION "${SUNDIALS_VERSION}, ${HINFCON_SUNDIALS_KIND}")  # for hinfcon bench
find_package(NLopt 2.7 REQUIRED CONFIG HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt)
if(NOT TARGET NLopt::nlopt AND TARGET NLopt::nlopt_cxx)
  add_library(NLopt::nlopt ALIAS NLopt::nlopt_cxx)
endif()
find_package(Ceres 2.1 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS unit_test_framework iostreams filesystem)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_program(GNUPLOT_EXECUTABLE gnuplot REQUIRED)

add_library(hinfcon_warnings INTERFACE)
target_compile_options(hinfcon_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(HINFCON_SANITIZE)
  # Every finding stops the program (-fno-sanitize-recover=all): a test under the sanitizers fails
  # on the first report. Run-time options and the suppressions of third-party leaks:
  # tests/sanitizers/ (set on every CTest test of such a build).
  #
  # Four of UBSan's checks are left out, since ASan covers what they find in this code and they
  # cost more than all the other instrumentation together: object-size (an access past its object,
  # which ASan's shadow memory reports at run time), null (a load through a null pointer, which
  # ASan reports as a SEGV with its stack), alignment and pointer-overflow. On Eigen's inlined
  # kernels they put a check on nearly every reference and pointer step. Measured with clang 14 at
  # -O1: analysis/src/conditions/sampled_conditions.cpp compiled in 53.6 s of CPU with them and
  # 33.3 s without, the sanitizer build's sources in 1,562 s and 1,217 s (summed per source); and
  # with them the programs ran 10 to 60 times slower than in the normal build: the former short
  # variant of scenario.puma560_plane took 101 s, without them 3.7 s. (A null dereference the
  # compiler can prove is UB it may optimise on, and is no longer reported; a null pointer met at
  # run time is, by ASan.) The checks that find what ASan cannot
  # stay: signed overflow, shifts, division by zero, float-to-int overflow, array bounds, bool and
  # enum values, vptr (a static_cast to the wrong derived class, e.g. a law's workspace), missing
  # returns, unreachable and the builtins.
  target_compile_options(hinfcon_warnings INTERFACE -fsanitize=address,undefined
                         -fno-sanitize=alignment,null,object-size,pointer-overflow
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(hinfcon_warnings INTERFACE -fsanitize=address,undefined
                      -fno-sanitize-recover=all)
endif()
if(HINFCON_FUZZ)
  # Coverage instrumentation for libFuzzer in all of hinfcon's code (the fuzz targets link the
  # libFuzzer runtime with -fsanitize=fuzzer; the other programs get the sanitizers' weak stubs).
  target_compile_options(hinfcon_warnings INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(HINFCON_EIGEN_NAN_INIT)
  target_compile_definitions(hinfcon_warnings INTERFACE EIGEN_INITIALIZE_MATRICES_BY_NAN)
endif()

add_subdirectory(lib)
add_subdirectory(analysis)
add_subdirectory(reports)
add_subdirectory(experiments)

if(HINFCON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- Install and export: hinfcon as a library (README "Using hinfcon as a library") ----------
# `cmake --install build --prefix P` installs libhinfcon, libhinfcon_analysis and
# libhinfcon_reports (static, as built), their headers, the `hinfcon` program (and hinfcon-mpi when
# built), copies of the built-in scenarios and the CMake package hinfcon (cmake/): targets
# hinfcon::hinfcon, hinfcon::analysis and hinfcon::reports, the names of the ALIASes used in this
# tree. The libraries are static, so every private dependency is part of their link interface
# ($<LINK_ONLY:...>) and hinfconConfig.cmake finds each of them again (find_dependency).
# The built-in scenarios are compiled into libhinfcon (lib/CMakeLists.txt), so an installed library
# needs no data files to load them by name; share/hinfcon/scenarios holds the same files for users
# to copy and edit. examples/ builds against the installed package (.ci/example).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(HINFCON_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/hinfcon" CACHE STRING
    "Where hinfconConfig.cmake is installed, relative to the prefix")

set_target_properties(hinfcon_analysis PROPERTIES EXPORT_NAME analysis)
set_target_properties(hinfcon_reports PROPERTIES EXPORT_NAME reports)
foreach(t hinfcon hinfcon_analysis hinfcon_reports)
  target_include_directories(${t} INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
# Public headers of libhinfcon include Boost.Interval (common/interval.h, through sim/force_loop.h)
# and toml++ (common/toml_reader.h); in the build tree these come with hinfcon's own private links.
target_link_libraries(hinfcon INTERFACE $<INSTALL_INTERFACE:Boost::headers>
                      $<INSTALL_INTERFACE:tomlplusplus::tomlplusplus>)
if(HINFCON_SANITIZE)
  message(STATUS "hinfcon: a sanitizer build; a program linking its installed libraries must add "
                 "-fsanitize=address,undefined itself")
endif()

install(TARGETS hinfcon hinfcon_analysis hinfcon_reports EXPORT hinfconTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS hinfcon_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET hinfcon_mpi)
  install(TARGETS hinfcon_mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(DIRECTORY lib/include/ analysis/include/ reports/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
get_directory_property(HINFCON_SCENARIO_FILES DIRECTORY lib DEFINITION HINFCON_BUILTIN_SCENARIOS)
install(FILES ${HINFCON_SCENARIO_FILES} DESTINATION ${CMAKE_INSTALL_DATADIR}/hinfcon/scenarios)
# The published robot tables (lib/robots/: the PUMA 560, the Slotine-Li arm), files for
# `hinfcon inspect --robot FILE` and scenarios' [robot] sections; not compiled in.
file(GLOB HINFCON_ROBOT_FILES ${CMAKE_CURRENT_SOURCE_DIR}/lib/robots/*.toml)
install(FILES ${HINFCON_ROBOT_FILES} DESTINATION ${CMAKE_INSTALL_DATADIR}/hinfcon/robots)

# SUNDIALS: the components the libraries link, read off their link lists (so a component added
# beside cvodes is found by the package too). The -O3 build of .ci/build-sundials lives in this
# source tree (.deps/), which an installed package must not point into: its static libraries,
# headers and CMake files (3.5 MB) are installed with hinfcon, under
# ${CMAKE_INSTALL_LIBDIR}/hinfcon/sundials-VERSION-O3, and the package finds SUNDIALS there and
# nowhere else. With Debian's libsundials-dev the package finds that one, as this build did.
set(HINFCON_SUNDIALS_COMPONENTS "")
foreach(t hinfcon hinfcon_analysis hinfcon_reports)
  get_target_property(libs ${t} LINK_LIBRARIES)
  foreach(l IN LISTS libs)
    if(l MATCHES "^SUNDIALS::([A-Za-z0-9_]+)$")
      list(APPEND HINFCON_SUNDIALS_COMPONENTS ${CMAKE_MATCH_1})
    endif()
  endforeach()
endforeach()
list(REMOVE_DUPLICATES HINFCON_SUNDIALS_COMPONENTS)
set(HINFCON_SUNDIALS_BUNDLED_DIR "")
if(HINFCON_SUNDIALS_O3_PREFIX AND SUNDIALS_DIR STREQUAL "${HINFCON_SUNDIALS_O3_PREFIX}/lib/cmake/sundials")
  set(HINFCON_SUNDIALS_BUNDLED_DIR "${CMAKE_INSTALL_LIBDIR}/hinfcon/sundials-${SUNDIALS_VERSION}-O3")
  install(DIRECTORY "${HINFCON_SUNDIALS_O3_PREFIX}/include" "${HINFCON_SUNDIALS_O3_PREFIX}/lib"
          DESTINATION "${HINFCON_SUNDIALS_BUNDLED_DIR}")
  install(FILES "${HINFCON_SUNDIALS_O3_PREFIX}/hinfcon-sundials.stamp"
          DESTINATION "${HINFCON_SUNDIALS_BUNDLED_DIR}")
  # SUNDIALS is BSD-3-Clause: its notice goes with the binaries (Debian's copy of it).
  if(EXISTS /usr/share/doc/libsundials-dev/copyright)
    install(FILES /usr/share/doc/libsundials-dev/copyright DESTINATION "${HINFCON_SUNDIALS_BUNDLED_DIR}"
            RENAME COPYRIGHT)
  endif()
endif()

install(EXPORT hinfconTargets NAMESPACE hinfcon:: FILE hinfconTargets.cmake
        DESTINATION ${HINFCON_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/hinfconConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/hinfconConfig.cmake
                              INSTALL_DESTINATION ${HINFCON_INSTALL_CMAKEDIR}
                              PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_DATADIR)
# 0.x: a minor version may change the API.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hinfconConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hinfconConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/hinfconConfigVersion.cmake
        DESTINATION ${HINFCON_INSTALL_CMAKEDIR})
