cmake_minimum_required(VERSION 3.20)
project(truckmpc VERSION 0.1.0 LANGUAGES CXX)

# Model Predictive Control of an autonomous heavy truck. Apache-2.0.
option(TRUCKMPC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TRUCKMPC_BUILD_BENCH "Build the Google Benchmark executables" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

set(TRUCKMPC_WARNINGS -Wall -Wextra -Wpedantic)

# The library: every module's sources, one target. New files are picked up on reconfigure.
file(GLOB_RECURSE TRUCKMPC_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(truckmpc STATIC ${TRUCKMPC_SOURCES})
add_library(truckmpc::truckmpc ALIAS truckmpc)
target_include_directories(truckmpc
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(truckmpc PRIVATE ${TRUCKMPC_WARNINGS})
target_compile_features(truckmpc PUBLIC cxx_std_20)
target_link_libraries(truckmpc PUBLIC Eigen3::Eigen PRIVATE yaml-cpp $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
set_target_properties(truckmpc PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME truckmpc)
# Where the shipped data (vehicles/, scenarios/, data/, tools/) lives when run from the build tree.
target_compile_definitions(truckmpc PRIVATE TRUCKMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TRUCKMPC_DATA_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/truckmpc")

# The command-line tool.
add_executable(truckmpc_app apps/truckmpc/main.cpp)
set_target_properties(truckmpc_app PROPERTIES OUTPUT_NAME truckmpc RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(truckmpc_app PRIVATE ${TRUCKMPC_WARNINGS})
target_link_libraries(truckmpc_app PRIVATE truckmpc CLI11::CLI11 nlohmann_json::nlohmann_json)

# Install and export, so that a downstream project can find_package(truckmpc).
install(TARGETS truckmpc EXPORT truckmpcTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS truckmpc_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/truckmpc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY vehicles scenarios tools data DESTINATION ${CMAKE_INSTALL_DATADIR}/truckmpc OPTIONAL)
install(EXPORT truckmpcTargets NAMESPACE truckmpc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/truckmpc)
configure_package_config_file(cmake/truckmpcConfig.cmake.in ${PROJECT_BINARY_DIR}/truckmpcConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/truckmpc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/truckmpcConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/truckmpcConfig.cmake ${PROJECT_BINARY_DIR}/truckmpcConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/truckmpc)

if(TRUCKMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TRUCKMPC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
