# Unit tests of core/ and the plugin ABI; host/ and eval/ tests live in their subfolders.

# GCC 12 with -fsanitize=address warns maybe-uninitialized inside libstdc++'s
# <regex> (std::function in _State, used by the e2e and frei0r tests): a known
# false positive of that pairing, not of our code.
if(AEROSTAB_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-maybe-uninitialized)
endif()
# Helpers several test files share (tests/support/): the plugin loader, the
# process runner, generated frames and clips.
include_directories(${CMAKE_CURRENT_SOURCE_DIR}/support)

add_executable(core_tests
  test_similarity.cpp
  test_ransac.cpp
  test_smoother.cpp
  test_analysis_log.cpp
  test_render_plan.cpp
  test_analyzer.cpp
  test_robustness.cpp
  test_parallax.cpp
  test_residual_scoring.cpp
  test_point_tracker.cpp
  test_frame_difference.cpp
  test_planar.cpp
  test_neighbour_fill.cpp
)
target_link_libraries(core_tests PRIVATE aerostab_core GTest::gtest_main)
target_compile_definitions(core_tests PRIVATE AEROSTAB_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60)

add_executable(common_tests test_common.cpp)
target_link_libraries(common_tests PRIVATE aerostab_common GTest::gtest_main)
gtest_discover_tests(common_tests DISCOVERY_TIMEOUT 60)

# Moving-object detection and tracking (paper 4.2): the parts, and the whole
# on generated shaky clips with known tracks (detection_fixture.hpp). The
# clip tests take a few seconds each; they print their figures ("[ figures  ]").
add_executable(detection_tests test_moving_objects.cpp)
target_link_libraries(detection_tests PRIVATE aerostab_core GTest::gtest_main)
# The aeroeval synth scenes and scores (tests/test_moving_objects.cpp, SynthScene).
if(TARGET aerostab_eval)
  target_link_libraries(detection_tests PRIVATE aerostab_eval)
  target_compile_definitions(detection_tests PRIVATE AEROSTAB_HAVE_EVAL=1)
endif()
target_compile_definitions(detection_tests PRIVATE AEROSTAB_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")
gtest_discover_tests(detection_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS detection)

# Regression tests for the findings of the fuzz targets (fuzz/, scripts/fuzz.sh).
add_executable(parser_regression_tests test_parsers_fuzz_regressions.cpp)
target_link_libraries(parser_regression_tests PRIVATE aerostab_core aerostab_eval GTest::gtest_main)
gtest_discover_tests(parser_regression_tests DISCOVERY_TIMEOUT 60)

add_executable(plugin_tests test_plugin_abi.cpp test_plugin_objects.cpp test_plugin_planar.cpp test_plugin_stale_log.cpp
  test_plugin_fill.cpp test_frame_fingerprint.cpp ${PROJECT_SOURCE_DIR}/plugin/src/frame_fingerprint.cpp)
target_include_directories(plugin_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src)
target_link_libraries(plugin_tests PRIVATE aerostab_plugin_abi GTest::gtest_main ${CMAKE_DL_LIBS} ${OpenCV_LIBS})
target_compile_definitions(plugin_tests PRIVATE AEROSTAB_PLUGIN_PATH="$<TARGET_FILE:aerostab_plugin>")
add_dependencies(plugin_tests aerostab_plugin)
gtest_discover_tests(plugin_tests DISCOVERY_TIMEOUT 60)

# The parameter registry, linked in from the plugin's objects, and through the ABI.
add_executable(param_registry_tests test_param_registry.cpp)
target_include_directories(param_registry_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src)
target_link_libraries(param_registry_tests PRIVATE aerostab_plugin_objects GTest::gtest_main ${CMAKE_DL_LIBS} ${OpenCV_LIBS})
target_compile_definitions(param_registry_tests PRIVATE AEROSTAB_PLUGIN_PATH="$<TARGET_FILE:aerostab_plugin>")
add_dependencies(param_registry_tests aerostab_plugin)
gtest_discover_tests(param_registry_tests DISCOVERY_TIMEOUT 60)

# The camera path (core's l1_path, render_plan, zoom) and the plugin's path CSV.
add_executable(camera_path_tests test_camera_path.cpp)
target_include_directories(camera_path_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src)
target_link_libraries(camera_path_tests PRIVATE aerostab_plugin_objects GTest::gtest_main)
gtest_discover_tests(camera_path_tests DISCOVERY_TIMEOUT 60)

foreach(sub host eval e2e frei0r)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
