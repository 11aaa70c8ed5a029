# libFuzzer targets, one per input parser (docs/fuzzing.md).
#
# Built only with clang and -DMONOCAP_FUZZ=ON. Works on its own:
#   cmake -S fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DMONOCAP_FUZZ=ON
#   cmake --build build-fuzz -j2
# or from a parent project that does add_subdirectory(fuzz).
#
# The parsers and what they need (util skeleton camera kinematics lifting io,
# and the two eval files the seed generator uses) are compiled again here,
# with coverage (-fsanitize=fuzzer-no-link) and ASan + UBSan, into a private
# static library; nothing needs OpenCV. The targets link with
# -fsanitize=fuzzer,address,undefined; make_seeds (a normal program) with
# ASan + UBSan only.
cmake_minimum_required(VERSION 3.22)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(monocap_fuzz LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(nlohmann_json 3.10 REQUIRED)
endif()

option(MONOCAP_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(NOT MONOCAP_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "MONOCAP_FUZZ needs clang (got ${CMAKE_CXX_COMPILER_ID}): fuzz targets not built")
  return()
endif()

get_filename_component(MONOCAP_FUZZ_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
set(src "${MONOCAP_FUZZ_ROOT}/src/monocap")
set(fuzz_lib_sources)
foreach(module util skeleton camera kinematics lifting io)
  file(GLOB module_sources CONFIGURE_DEPENDS ${src}/${module}/*.cc)
  list(FILTER module_sources EXCLUDE REGEX "_test\\.cc$")
  list(APPEND fuzz_lib_sources ${module_sources})
endforeach()
list(APPEND fuzz_lib_sources ${src}/eval/synthetic_motion.cc ${src}/eval/virtual_camera.cc)

# -O1 -g1 (line tables): fast enough, stacks with lines; assertions on (no NDEBUG): Eigen's
# and libstdc++'s (_GLIBCXX_ASSERTIONS: bounds-checked operator[]) checks
# turn silent out-of-range reads into findings.
set(fuzz_common_flags -O1 -g1 -fno-omit-frame-pointer -D_GLIBCXX_ASSERTIONS
    -fno-sanitize-recover=undefined)

add_library(monocap_fuzz_lib STATIC ${fuzz_lib_sources})
# Unity build, as the main library (../src/monocap/CMakeLists.txt).
set_target_properties(monocap_fuzz_lib PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
target_include_directories(monocap_fuzz_lib PUBLIC ${MONOCAP_FUZZ_ROOT}/src)
target_link_libraries(monocap_fuzz_lib PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_options(monocap_fuzz_lib PRIVATE ${fuzz_common_flags}
                       -fsanitize=fuzzer-no-link,address,undefined)
target_compile_options(monocap_fuzz_lib INTERFACE ${fuzz_common_flags})

set(MONOCAP_FUZZ_TARGETS fuzz_bvh fuzz_keypoints_json fuzz_openpose_json fuzz_coco_json
    fuzz_skeleton_json fuzz_init_json fuzz_poses_json fuzz_asf_amc fuzz_mmpose_json fuzz_yolo_txt
    fuzz_openpifpaf_json)
foreach(target ${MONOCAP_FUZZ_TARGETS})
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${target}.cc)
  target_link_libraries(${target} PRIVATE monocap_fuzz_lib)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

add_executable(make_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cc)
target_link_libraries(make_seeds PRIVATE monocap_fuzz_lib)
target_compile_options(make_seeds PRIVATE -fsanitize=address,undefined)
target_link_options(make_seeds PRIVATE -fsanitize=address,undefined)
