# aerostab.so: the C ABI (include/aerostab_plugin.h) over core/.
add_library(aerostab_plugin MODULE src/plugin.cpp src/param_registry.cpp)
set_target_properties(aerostab_plugin PROPERTIES
  OUTPUT_NAME aerostab PREFIX ""
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_include_directories(aerostab_plugin PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aerostab_plugin PRIVATE aerostab_core)
# Resolve everything at link time: a missing symbol must fail the build, not the host's dlopen.
target_link_options(aerostab_plugin PRIVATE -Wl,--no-undefined)

# Header-only target for hosts: the ABI header and nothing else.
add_library(aerostab_plugin_abi INTERFACE)
target_include_directories(aerostab_plugin_abi INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# frei0r filter: a sibling aerostab.so in <build>/frei0r-1/ that ffmpeg (-vf frei0r),
# MLT (melt, Kdenlive, Shotcut) and GStreamer (frei0r-filter-aerostab) load. The
# adapter (src/frei0r_adapter.cpp) talks to the same C ABI, compiled into the same
# module from the same sources, over the same core. See docs/frei0r.md.
find_path(AEROSTAB_FREI0R_INCLUDE_DIR frei0r.h)
option(AEROSTAB_BUILD_FREI0R "Build the frei0r filter (needs frei0r.h, Debian: frei0r-plugins-dev)" ON)
if(AEROSTAB_BUILD_FREI0R AND AEROSTAB_FREI0R_INCLUDE_DIR)
  add_library(aerostab_frei0r MODULE src/frei0r_adapter.cpp src/plugin.cpp src/param_registry.cpp)
  set_target_properties(aerostab_frei0r PROPERTIES
    OUTPUT_NAME aerostab PREFIX ""
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/frei0r-1)
  target_include_directories(aerostab_frei0r PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${AEROSTAB_FREI0R_INCLUDE_DIR})
  target_link_libraries(aerostab_frei0r PRIVATE aerostab_core)
  target_link_options(aerostab_frei0r PRIVATE -Wl,--no-undefined)
  # ffmpeg, MLT and GStreamer all search /usr/local/lib/frei0r-1 and /usr/lib/frei0r-1
  # (not the multiarch libdir), or the directories in FREI0R_PATH.
  set(AEROSTAB_FREI0R_INSTALL_DIR "lib/frei0r-1" CACHE STRING
      "Where 'install' puts the frei0r aerostab.so (relative to CMAKE_INSTALL_PREFIX, or absolute)")
  install(TARGETS aerostab_frei0r LIBRARY DESTINATION ${AEROSTAB_FREI0R_INSTALL_DIR} COMPONENT frei0r)
elseif(AEROSTAB_BUILD_FREI0R)
  message(STATUS "frei0r.h not found (Debian: frei0r-plugins-dev): the frei0r filter is not built")
endif()
