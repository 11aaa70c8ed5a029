# One library, one module per folder. Sources: every *.cc of a module that is
# not a test (*_test.cc) and not the CLI (exe/). Tests are collected by
# ../../tests/CMakeLists.txt.
set(MONOCAP_MODULES util skeleton camera kinematics lifting io eval video render appearance tracking baselines marking)
set(MONOCAP_SOURCES)
foreach(module ${MONOCAP_MODULES})
  file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cc)
  list(FILTER module_sources EXCLUDE REGEX "_test\\.cc$")
  list(APPEND MONOCAP_SOURCES ${module_sources})
endforeach()

add_library(monocap ${MONOCAP_SOURCES})
add_library(monocap::monocap ALIAS monocap)
target_include_directories(monocap PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(monocap PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json ${MONOCAP_OPENCV_LIBS})
target_compile_options(monocap PRIVATE -Wall -Wextra)
# util/parallel.cc runs its loops on OpenCV's thread pool (TBB).
target_compile_definitions(monocap PRIVATE MONOCAP_PARALLEL_OPENCV=1)

# Precompiled headers (MONOCAP_PCH, on by default): the third-party headers
# nearly every file includes (Eigen, nlohmann-json, OpenCV core, CLI11, the
# standard library), parsed once per target instead of once per file; a third
# of the build's time. Each file still includes what it uses.
set(MONOCAP_PCH_HEADERS <algorithm> <array> <cmath> <filesystem> <fstream> <map>
    <memory> <optional> <sstream> <string> <vector>
    <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp>
    <opencv2/core.hpp> <opencv2/imgproc.hpp>)
set(MONOCAP_PCH_HEADERS ${MONOCAP_PCH_HEADERS} PARENT_SCOPE)
if(MONOCAP_PCH)
  target_precompile_headers(monocap PRIVATE ${MONOCAP_PCH_HEADERS})
endif()

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exe/*.cc)
list(FILTER cli_sources EXCLUDE REGEX "_test\\.cc$")
add_executable(monocap_cli ${cli_sources})
set_target_properties(monocap_cli PROPERTIES OUTPUT_NAME monocap)
target_link_libraries(monocap_cli PRIVATE monocap CLI11::CLI11)
# Unity build (MONOCAP_UNITY): the library's and the CLI's files compiled
# 8 to a unit, so the templates they share (nlohmann-json, Eigen, CLI11) are
# instantiated once per unit; names in anonymous namespaces must therefore be
# unique across a target's files.
if(MONOCAP_UNITY)
  set_target_properties(monocap monocap_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
endif()
if(MONOCAP_PCH)
  target_precompile_headers(monocap_cli PRIVATE ${MONOCAP_PCH_HEADERS} <CLI/CLI.hpp>)
endif()
