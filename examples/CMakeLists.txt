# A program using an installed hinfcon (README "Using hinfcon as a library"):
#   cmake --install build --prefix P
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=P && cmake --build build-example
#   ./build-example/wall_contact
# .ci/example does exactly this in CI.
cmake_minimum_required(VERSION 3.16)
project(hinfcon_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(hinfcon 0.1 CONFIG REQUIRED)
message(STATUS "hinfcon ${hinfcon_VERSION} from ${hinfcon_DIR} (SUNDIALS from ${hinfcon_SUNDIALS_DIR})")

add_executable(wall_contact wall_contact.cpp)
target_link_libraries(wall_contact PRIVATE hinfcon::hinfcon hinfcon::analysis)
