# tests/frei0r/: the frei0r filter (target aerostab_frei0r, <build>/frei0r-1/aerostab.so)
# in the real hosts ffmpeg, melt (MLT) and gst-launch-1.0, on clips made at test time
# with aeroeval synth, measured with aeroeval shake against aerohost's output.
# Added by tests/CMakeLists.txt; needs GTest found. The hosts come from
# scripts/install-deps.sh (ffmpeg, melt, gstreamer1.0-*); a missing one fails its tests.
if(NOT TARGET aerostab_frei0r OR NOT TARGET aerohost OR NOT TARGET aeroeval)
  message(STATUS "tests/frei0r: the frei0r filter, aerohost or aeroeval is not built; frei0r host tests skipped")
  return()
endif()

find_program(AEROSTAB_FFMPEG ffmpeg REQUIRED)
find_program(AEROSTAB_FFPROBE ffprobe REQUIRED)
find_program(AEROSTAB_MELT melt)
find_program(AEROSTAB_GST_LAUNCH gst-launch-1.0)
find_program(AEROSTAB_GST_INSPECT gst-inspect-1.0)
foreach(_p AEROSTAB_MELT AEROSTAB_GST_LAUNCH AEROSTAB_GST_INSPECT)
  if(NOT ${_p})
    message(WARNING "tests/frei0r: ${_p} not found; its tests will fail (run scripts/install-deps.sh)")
    set(${_p} "")
  endif()
endforeach()

# Built with the sanitizers (make sanitize: AEROSTAB_SANITIZE, AEROSTAB_FUZZ), the
# filter is instrumented but ffmpeg, melt and GStreamer are not: the ASan runtime
# must come first in the process, so the host commands preload it. gcc's runtimes
# are libasan.so and libubsan.so (the module needs both); clang's is the one
# shared libclang_rt.asan-<arch>.so, which also carries UBSan's handlers (and the
# coverage callbacks of -fsanitize=fuzzer-no-link): clang links its runtime
# statically into executables and leaves the module's references to the process.
# Leak checking is off in those processes only: LSan would report the hosts' own
# exit-time allocations and fail them; our code's leaks are caught by the ABI and
# core tests.
set(_host_cmd_prefix "")
if(AEROSTAB_WITH_SANITIZERS)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    set(_sanitizer_runtimes libasan.so libubsan.so)
  elseif(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    set(_sanitizer_runtimes libclang_rt.asan-${CMAKE_SYSTEM_PROCESSOR}.so)
  else()
    message(FATAL_ERROR "tests/frei0r: no sanitizer runtime to preload known for ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(_preload "")
  foreach(_rt ${_sanitizer_runtimes})
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${_rt}
                    OUTPUT_VARIABLE _rt_path OUTPUT_STRIP_TRAILING_WHITESPACE)
    # -print-file-name echoes the bare name when it finds no such file.
    if(NOT IS_ABSOLUTE "${_rt_path}" OR NOT EXISTS "${_rt_path}")
      message(FATAL_ERROR "tests/frei0r: ${CMAKE_CXX_COMPILER} has no ${_rt} to preload into the hosts")
    endif()
    list(APPEND _preload "${_rt_path}")
  endforeach()
  list(JOIN _preload ":" _preload)
  # $ASAN_OPTIONS is the shell's at run time (make sanitize sets log_path); detect_leaks=0 last wins.
  set(_host_cmd_prefix "env LD_PRELOAD=${_preload} ASAN_OPTIONS=$ASAN_OPTIONS:detect_leaks=0 ")
endif()
foreach(_p AEROSTAB_FFMPEG AEROSTAB_MELT AEROSTAB_GST_LAUNCH AEROSTAB_GST_INSPECT)
  set(${_p}_CMD "")
  if(${_p})
    set(${_p}_CMD "${_host_cmd_prefix}${${_p}}")
  endif()
endforeach()

add_executable(frei0r_host_tests test_frei0r_hosts.cpp)
target_link_libraries(frei0r_host_tests PRIVATE GTest::gtest_main)
add_dependencies(frei0r_host_tests aerostab_frei0r aerostab_plugin aerohost aeroeval)
target_compile_definitions(frei0r_host_tests PRIVATE
  FREI0R_DIR="$<TARGET_FILE_DIR:aerostab_frei0r>"
  ABI_PLUGIN="$<TARGET_FILE:aerostab_plugin>"
  AEROHOST_BIN="$<TARGET_FILE:aerohost>"
  AEROEVAL_BIN="$<TARGET_FILE:aeroeval>"
  FFMPEG_BIN="${AEROSTAB_FFMPEG_CMD}"
  FFPROBE_BIN="${AEROSTAB_FFPROBE}"
  MELT_BIN="${AEROSTAB_MELT_CMD}"
  GST_LAUNCH_BIN="${AEROSTAB_GST_LAUNCH_CMD}"
  GST_INSPECT_BIN="${AEROSTAB_GST_INSPECT_CMD}"
  SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  FREI0R_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}/frei0r-test-data")

# One ctest test per TEST, so ctest -j runs them in parallel; frei0r.setup makes
# the clips once, frei0r.reference_clip / _odd aerohost's reference figures on
# two of them (fixtures: only the tests comparing with aerohost wait for them),
# and frei0r.melt_threads compares its log with frei0r.melt_two_pass's.
function(aerostab_frei0r_test name filter)
  add_test(NAME frei0r.${name} COMMAND frei0r_host_tests --gtest_filter=${filter})
  set_tests_properties(frei0r.${name} PROPERTIES LABELS frei0r TIMEOUT 240 ${ARGN})
endfunction()
aerostab_frei0r_test(setup Setup.Clips FIXTURES_SETUP frei0r_clips)
aerostab_frei0r_test(reference_clip Setup.ReferenceClip FIXTURES_REQUIRED frei0r_clips FIXTURES_SETUP frei0r_ref_clip)
aerostab_frei0r_test(reference_odd Setup.ReferenceOdd FIXTURES_REQUIRED frei0r_clips FIXTURES_SETUP frei0r_ref_odd)
aerostab_frei0r_test(query Frei0r.QueryTouchesNoFile)
aerostab_frei0r_test(ffmpeg_two_pass Frei0r.FfmpegTwoPass)
aerostab_frei0r_test(ffmpeg_without_frame_times Frei0r.FfmpegWithoutFrameTimes)
aerostab_frei0r_test(melt_two_pass Frei0r.MeltTwoPass FIXTURES_SETUP frei0r_melt_log)
aerostab_frei0r_test(gst_two_pass Frei0r.GstTwoPass)
set_tests_properties(frei0r.ffmpeg_two_pass frei0r.melt_two_pass frei0r.gst_two_pass
  PROPERTIES FIXTURES_REQUIRED "frei0r_clips;frei0r_ref_clip")
set_tests_properties(frei0r.ffmpeg_without_frame_times PROPERTIES FIXTURES_REQUIRED "frei0r_clips;frei0r_ref_odd")
aerostab_frei0r_test(melt_threads Frei0r.MeltThreadsGiveTheSameLog)
set_tests_properties(frei0r.melt_threads PROPERTIES FIXTURES_REQUIRED "frei0r_clips;frei0r_melt_log" TIMEOUT 480)
aerostab_frei0r_test(ffmpeg_draws_tracks Frei0r.FfmpegDrawsTracks FIXTURES_REQUIRED frei0r_clips)
aerostab_frei0r_test(ffmpeg_bad_logs Frei0r.FfmpegBadLogs FIXTURES_REQUIRED frei0r_clips)
aerostab_frei0r_test(melt_bad_logs Frei0r.MeltBadLogs FIXTURES_REQUIRED frei0r_clips)
aerostab_frei0r_test(gst_bad_logs Frei0r.GstBadLogs FIXTURES_REQUIRED frei0r_clips)

# The shared pass-1 analysis fed by several instances on an exact schedule
# (the filter loaded in-process, as a host loads it; no host program needed).
add_executable(frei0r_reorder_tests test_frei0r_reorder.cpp)
target_include_directories(frei0r_reorder_tests PRIVATE ${AEROSTAB_FREI0R_INCLUDE_DIR})
target_link_libraries(frei0r_reorder_tests PRIVATE GTest::gtest_main ${CMAKE_DL_LIBS} ${OpenCV_LIBS})
add_dependencies(frei0r_reorder_tests aerostab_frei0r)
target_compile_definitions(frei0r_reorder_tests PRIVATE
  FREI0R_DIR="$<TARGET_FILE_DIR:aerostab_frei0r>"
  SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  FREI0R_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}/frei0r-test-data")
add_test(NAME frei0r.reorder COMMAND frei0r_reorder_tests)
set_tests_properties(frei0r.reorder PROPERTIES LABELS frei0r TIMEOUT 240)
