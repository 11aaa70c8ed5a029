cmake_minimum_required(VERSION 3.22)
project(monocap VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MONOCAP_BUILD_TESTS "Build the unit tests" ON)
option(MONOCAP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(MONOCAP_BUILD_EXAMPLES "Build the example programs" ON)
option(MONOCAP_PCH "Precompile the common third-party headers (faster builds)" ON)
option(MONOCAP_UNITY "Unity-build the library and the CLI (8 files per unit: half the build time)" ON)
option(MONOCAP_TESTS_O0 "Compile the test program's own sources at -O0 (faster builds)" ON)
option(MONOCAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(MONOCAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
# TOML (pose2sim calibration files); linked privately, see below.
find_package(tomlplusplus 3 REQUIRED)
set(MONOCAP_OPENCV_COMPONENTS core imgproc imgcodecs videoio video tracking highgui)
find_package(OpenCV 4 REQUIRED COMPONENTS ${MONOCAP_OPENCV_COMPONENTS})
set(MONOCAP_OPENCV_LIBS ${OpenCV_LIBS})

add_subdirectory(src/monocap)
target_link_libraries(monocap PRIVATE tomlplusplus::tomlplusplus)

if(MONOCAP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(MONOCAP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(MONOCAP_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# Installation: headers, library, CMake package (find_package(monocap)).
include(CMakePackageConfigHelpers)
install(TARGETS monocap EXPORT monocapTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS monocap_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY src/monocap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h" PATTERN "exe" EXCLUDE)
install(EXPORT monocapTargets NAMESPACE monocap:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/monocap)
string(REPLACE ";" " " MONOCAP_OPENCV_COMPONENTS_STR "${MONOCAP_OPENCV_COMPONENTS}")
configure_package_config_file(cmake/monocapConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/monocapConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/monocap)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/monocapConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/monocapConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/monocapConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/monocap)
