# fuzz/: libFuzzer targets, one per parser of untrusted text (fuzz_<name>.cpp,
# seeds in corpus/<name>/). Added by the top-level CMakeLists with
# -DAEROSTAB_FUZZ=ON, which also compiles every library with
# -fsanitize=fuzzer-no-link,address,undefined; scripts/fuzz.sh (make fuzz)
# builds the target `fuzzers` in build-san/ (scripts/sanitized_build.sh, clang)
# and runs them.
add_custom_target(fuzzers)

function(aerostab_fuzzer name)
  add_executable(fuzz_${name} fuzz_${name}.cpp ${ARGN})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers fuzz_${name})
endfunction()

aerostab_fuzzer(analysis_log)
target_link_libraries(fuzz_analysis_log PRIVATE aerostab_core)

# The plugin's objects are linked in (aerostab.so is a MODULE, not linkable).
set(_plugin_src ${PROJECT_SOURCE_DIR}/plugin/src)
aerostab_fuzzer(params)
target_include_directories(fuzz_params PRIVATE ${_plugin_src})
target_link_libraries(fuzz_params PRIVATE aerostab_plugin_objects)

# aerohost's argument parsing (host/, library aerohost_arguments), then the
# plugin's value parser for each -p.
aerostab_fuzzer(aerohost_args)
target_include_directories(fuzz_aerohost_args PRIVATE ${_plugin_src})
target_link_libraries(fuzz_aerohost_args PRIVATE aerohost_arguments aerostab_plugin_objects)

if(TARGET aerostab_frei0r)
  aerostab_fuzzer(frei0r_log)
  target_include_directories(fuzz_frei0r_log PRIVATE ${_plugin_src} ${AEROSTAB_FREI0R_INCLUDE_DIR})
  target_link_libraries(fuzz_frei0r_log PRIVATE aerostab_frei0r_adapter aerostab_plugin_objects)
else()
  message(STATUS "fuzz: the frei0r filter is not built (no frei0r.h); fuzz_frei0r_log skipped")
endif()

# Only the eval sources the parsers need, not all of aerostab_eval.
set(_eval_src ${PROJECT_SOURCE_DIR}/eval/src)
aerostab_fuzzer(mot ${_eval_src}/mot.cpp)
aerostab_fuzzer(path_csv ${_eval_src}/path_csv.cpp ${_eval_src}/camera.cpp)
foreach(_t fuzz_mot fuzz_path_csv)
  target_include_directories(${_t} PRIVATE ${PROJECT_SOURCE_DIR}/eval/include)
  target_include_directories(${_t} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(${_t} PRIVATE opencv_core)
endforeach()
