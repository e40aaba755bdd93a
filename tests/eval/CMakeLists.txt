# Tests of eval/: the aerostab_eval library in memory, and the aeroeval CLI.
# Added by tests/CMakeLists.txt (add_subdirectory(eval)); needs GTest found.
include(GoogleTest)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

set(_aeroeval_samples "${CMAKE_CURRENT_SOURCE_DIR}/../../samples")

add_executable(eval_tests
  test_lowpass.cpp
  test_synth.cpp
  test_shake_metric.cpp
  test_movers.cpp
  test_detection.cpp
  test_metrics.cpp
  test_world3d.cpp
  test_large_mover.cpp
  test_output_motion.cpp
  test_photometric_validity.cpp
)
# aerostab_core: the Hungarian assignment and box IoU that the scores use.
target_link_libraries(eval_tests PRIVATE aerostab_eval aerostab_core opencv_imgcodecs GTest::gtest_main)
target_compile_definitions(eval_tests PRIVATE AEROSTAB_SAMPLES_DIR="${_aeroeval_samples}")
gtest_discover_tests(eval_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS eval)

if(TARGET aeroeval)
  add_executable(eval_cli_tests test_cli.cpp)
  target_link_libraries(eval_cli_tests PRIVATE GTest::gtest_main)
  target_compile_definitions(eval_cli_tests PRIVATE
    AEROEVAL_BIN="$<TARGET_FILE:aeroeval>"
    AEROSTAB_SAMPLES_DIR="${_aeroeval_samples}")
  add_dependencies(eval_cli_tests aeroeval)
  gtest_discover_tests(eval_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS eval)

  # The camera-path evaluation (issue 14): large-mover scenes, output motion,
  # plot-path, compare --variants.
  add_executable(eval_path_cli_tests test_path_eval_cli.cpp)
  target_link_libraries(eval_path_cli_tests PRIVATE opencv_core opencv_imgcodecs GTest::gtest_main)
  target_include_directories(eval_path_cli_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(eval_path_cli_tests PRIVATE
    AEROEVAL_BIN="$<TARGET_FILE:aeroeval>"
    AEROSTAB_SAMPLES_DIR="${_aeroeval_samples}")
  add_dependencies(eval_path_cli_tests aeroeval)
  gtest_discover_tests(eval_path_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS eval)
endif()
