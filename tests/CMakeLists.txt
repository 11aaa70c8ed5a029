# Unit tests live beside their modules (src/monocap/<module>/*_test.cc);
# integration tests live here.
file(GLOB unit_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/monocap/*/*_test.cc)
file(GLOB integration_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
add_executable(monocap_tests ${unit_tests} ${integration_tests}
               ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cc)
target_include_directories(monocap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(monocap_tests PRIVATE monocap GTest::gtest GTest::gtest_main)
target_compile_definitions(monocap_tests PRIVATE
  MONOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MONOCAP_CLI="$<TARGET_FILE:monocap_cli>")
add_dependencies(monocap_tests monocap_cli)
# The test program's own sources unoptimised (MONOCAP_TESTS_O0, on by
# default): they are gtest cases calling into the library, which keeps the
# build type's optimisation; compiling them at -O0 halves their build time.
if(MONOCAP_TESTS_O0)
  target_compile_options(monocap_tests PRIVATE -O0)
endif()
if(MONOCAP_PCH)
  target_precompile_headers(monocap_tests PRIVATE ${MONOCAP_PCH_HEADERS} <gtest/gtest.h>)
endif()
include(GoogleTest)
gtest_discover_tests(monocap_tests DISCOVERY_TIMEOUT 60)

# The installed package works for a program outside this tree.
add_test(NAME InstalledPackageConsumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(InstalledPackageConsumer PROPERTIES TIMEOUT 600)

# The exported BVH of lifted motion, re-read by three.js, matches poses.json.
add_test(NAME BvhThreeJsEndToEnd
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bvh_three_cli_test.sh $<TARGET_FILE:monocap_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(BvhThreeJsEndToEnd PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# The same BVH files imported by Blender itself (its BVH importer, the
# settings docs/bvh.md gives) put every joint where poses.json says.
add_test(NAME BvhBlenderImportEndToEnd
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bvh_blender_cli_test.sh $<TARGET_FILE:monocap_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(BvhBlenderImportEndToEnd PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# The tracking example (library API alone) writes what `monocap track` writes.
if(MONOCAP_BUILD_EXAMPLES)
  add_test(NAME ExampleTrackVideoMatchesTheCli
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/example_track_test.sh $<TARGET_FILE:monocap_cli>
                   $<TARGET_FILE:track_video>)
  set_tests_properties(ExampleTrackVideoMatchesTheCli PROPERTIES TIMEOUT 300)
  add_test(NAME ExampleLiftKeypointsMatchesTheCli
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/example_lift_test.sh $<TARGET_FILE:monocap_cli>
                   $<TARGET_FILE:lift_keypoints>)
  set_tests_properties(ExampleLiftKeypointsMatchesTheCli PROPERTIES TIMEOUT 300)
endif()
