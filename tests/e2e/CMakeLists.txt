# End-to-end tests: aeroeval synth -> aerohost + aerostab.so -> decode back + aeroeval shake.
include(GoogleTest)
add_executable(e2e_tests test_end_to_end.cpp)
target_link_libraries(e2e_tests PRIVATE aerostab_media GTest::gtest_main)
add_dependencies(e2e_tests aerohost aerostab_plugin aeroeval)
target_compile_definitions(e2e_tests PRIVATE
  AEROHOST_BIN="$<TARGET_FILE:aerohost>"
  AEROSTAB_PLUGIN="$<TARGET_FILE:aerostab_plugin>"
  AEROEVAL_BIN="$<TARGET_FILE:aeroeval>"
  AEROSTAB_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  E2E_DIR="${CMAKE_CURRENT_BINARY_DIR}/e2e-data")
# One ctest test per TEST, so ctest -j runs them side by side; e2e.setup makes
# the clip once (a fixture).
function(aerostab_e2e_test name filter)
  add_test(NAME e2e.${name} COMMAND e2e_tests --gtest_filter=${filter})
  set_tests_properties(e2e.${name} PROPERTIES TIMEOUT 300 LABELS e2e ${ARGN})
endfunction()
aerostab_e2e_test(setup Setup.ShakyClip FIXTURES_SETUP e2e_clip)
aerostab_e2e_test(steadier EndToEnd.StabilizedClipKeepsEveryFrameAndIsSteadier FIXTURES_REQUIRED e2e_clip)
aerostab_e2e_test(replay EndToEnd.SecondPassReplaysTheLogWithOtherSmoothing FIXTURES_REQUIRED e2e_clip)
aerostab_e2e_test(bad_input EndToEnd.BadLogAndBadParametersFailWithoutOutput FIXTURES_REQUIRED e2e_clip)
aerostab_e2e_test(scene_cut EndToEnd.SceneCutRestartsThePath)
