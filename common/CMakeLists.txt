# Small helpers shared by the plugin, the host and the evaluation tool
# (never by core/, which does no I/O): paths, write-to-temp-then-rename and the validity-mask file.
add_library(aerostab_common STATIC src/paths.cpp src/atomic_file.cpp src/mask_file.cpp)
target_include_directories(aerostab_common PUBLIC include)
