# tests/host/: tests of aerohost and the media library. They run the real
# aerohost binary against a fake plugin (fake_plugin.c) on clips made at test
# time with the ffmpeg CLI. Expects GTest (found by the including CMakeLists)
# and the targets aerohost (host/) and aerostab_media (media/).
include(GoogleTest)

find_program(AEROSTAB_FFMPEG ffmpeg REQUIRED)
find_program(AEROSTAB_FFPROBE ffprobe REQUIRED)

# The damaged-input generator (tests/tools), built with these tests.
if(NOT TARGET aerostab_damage)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../tools ${CMAKE_CURRENT_BINARY_DIR}/../tools)
endif()

set(_abi_include ${CMAKE_CURRENT_SOURCE_DIR}/../../plugin/include)

# Pass-through plugin, and two broken variants for the ABI checks.
add_library(aerohost_fake_plugin MODULE fake_plugin.c)
add_library(aerohost_fake_plugin_abi99 MODULE fake_plugin.c)
add_library(aerohost_fake_plugin_null MODULE fake_plugin.c)
target_compile_definitions(aerohost_fake_plugin_abi99 PRIVATE FAKE_ABI_VERSION=99)
target_compile_definitions(aerohost_fake_plugin_null PRIVATE FAKE_RETURN_NULL=1)
foreach(_t aerohost_fake_plugin aerohost_fake_plugin_abi99 aerohost_fake_plugin_null)
  target_include_directories(${_t} PRIVATE ${_abi_include})
  set_target_properties(${_t} PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden)
endforeach()

add_executable(test_aerohost test_aerohost.cpp)
target_link_libraries(test_aerohost PRIVATE aerostab_media aerostab_common GTest::gtest_main)
add_dependencies(test_aerohost aerohost aerohost_fake_plugin aerohost_fake_plugin_abi99 aerohost_fake_plugin_null)
target_compile_definitions(test_aerohost PRIVATE
  AEROHOST_BIN="$<TARGET_FILE:aerohost>"
  FAKE_PLUGIN="$<TARGET_FILE:aerohost_fake_plugin>"
  FAKE_PLUGIN_ABI99="$<TARGET_FILE:aerohost_fake_plugin_abi99>"
  FAKE_PLUGIN_NULL="$<TARGET_FILE:aerohost_fake_plugin_null>"
  FFMPEG_BIN="${AEROSTAB_FFMPEG}"
  FFPROBE_BIN="${AEROSTAB_FFPROBE}"
  HOST_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}/host-test-data")

# With the whole project configured, one test also runs the real plugin
# (skipped in a build of host/ alone).
if(TARGET aerostab_plugin)
  target_compile_definitions(test_aerohost PRIVATE REAL_PLUGIN="$<TARGET_FILE:aerostab_plugin>")
  add_dependencies(test_aerohost aerostab_plugin)
endif()

gtest_discover_tests(test_aerohost
  TEST_PREFIX "host."
  DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 120 LABELS host)

# aerohost's argument parsing alone (the library the fuzz target links too).
add_executable(test_aerohost_arguments test_aerohost_arguments.cpp)
target_link_libraries(test_aerohost_arguments PRIVATE aerohost_arguments GTest::gtest_main)
gtest_discover_tests(test_aerohost_arguments
  TEST_PREFIX "host."
  DISCOVERY_TIMEOUT 30
  PROPERTIES LABELS host)

# Damaged and unusual inputs (truncated, corrupt, dropped and frozen frames,
# 16x16 to 4K, 4:2:2/4:4:4) and a full disk (RLIMIT_FSIZE); the inputs are
# made with aerostab_damage (tests/tools). Uses the real plugin when built.
add_executable(test_damaged_inputs test_damaged_inputs.cpp)
target_link_libraries(test_damaged_inputs PRIVATE GTest::gtest_main)
add_dependencies(test_damaged_inputs aerohost aerohost_fake_plugin aerostab_damage)
target_compile_definitions(test_damaged_inputs PRIVATE
  AEROHOST_BIN="$<TARGET_FILE:aerohost>"
  FAKE_PLUGIN="$<TARGET_FILE:aerohost_fake_plugin>"
  DAMAGE_BIN="$<TARGET_FILE:aerostab_damage>"
  FFMPEG_BIN="${AEROSTAB_FFMPEG}"
  FFPROBE_BIN="${AEROSTAB_FFPROBE}"
  AEROSTAB_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  HOST_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}/host-test-data")
if(TARGET aerostab_plugin)
  target_compile_definitions(test_damaged_inputs PRIVATE REAL_PLUGIN="$<TARGET_FILE:aerostab_plugin>")
  add_dependencies(test_damaged_inputs aerostab_plugin)
endif()
# The 10-bit end-to-end test measures the residual shake with aeroeval.
if(TARGET aeroeval)
  target_compile_definitions(test_damaged_inputs PRIVATE AEROEVAL_BIN="$<TARGET_FILE:aeroeval>")
  add_dependencies(test_damaged_inputs aeroeval)
endif()
gtest_discover_tests(test_damaged_inputs
  TEST_PREFIX "host."
  DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 120 LABELS host)

# aerohost's moving-object options (--tracks, --tracks-coords, --draw-tracks)
# with the real plugin; needs the whole project (skipped in a build of host/ alone).
if(TARGET aerostab_plugin)
  add_executable(test_aerohost_tracks test_aerohost_tracks.cpp)
  target_link_libraries(test_aerohost_tracks PRIVATE aerostab_media GTest::gtest_main ${OpenCV_LIBS})
  target_include_directories(test_aerohost_tracks SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  add_dependencies(test_aerohost_tracks aerohost aerohost_fake_plugin aerostab_plugin)
  target_compile_definitions(test_aerohost_tracks PRIVATE
    AEROHOST_BIN="$<TARGET_FILE:aerohost>"
    FAKE_PLUGIN="$<TARGET_FILE:aerohost_fake_plugin>"
    REAL_PLUGIN="$<TARGET_FILE:aerostab_plugin>"
    HOST_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}/host-test-data")
  gtest_discover_tests(test_aerohost_tracks
    TEST_PREFIX "host."
    DISCOVERY_TIMEOUT 30
    PROPERTIES TIMEOUT 120 LABELS "host;detection")
endif()
