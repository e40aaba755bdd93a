# host/: aerohost, the headless two-pass host. It dlopen()s the plugin, knows
# only plugin/include/aerostab_plugin.h and never links the core; video goes
# through aerostab_media (media/).

add_executable(aerohost src/aerohost.cpp)
# The C ABI header only (no target of plugin/ is linked).
target_include_directories(aerohost PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../plugin/include)
target_link_libraries(aerohost PRIVATE aerostab_media ${CMAKE_DL_LIBS})
