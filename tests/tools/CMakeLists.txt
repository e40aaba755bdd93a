# tests/tools/: helper programs the tests run.
#   aerostab_damage — damaged copies of a video (truncate, corrupt, drop, freeze);
#                     see damage.cpp. Needs aerostab_media (media/) for freeze.
add_executable(aerostab_damage damage.cpp)
target_link_libraries(aerostab_damage PRIVATE aerostab_media)
