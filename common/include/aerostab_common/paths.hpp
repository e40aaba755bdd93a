// paths.hpp — the few path manipulations the programs need, on '/'-separated
// strings (no filesystem access).
#pragma once

#include <string>

namespace aerostab_common {

// "a/b/c.mp4" -> "c.mp4"; "c.mp4" -> "c.mp4".
std::string base_name(const std::string& path);
// "a/b/c.mp4" -> "a/b/" (with the trailing '/'); "c.mp4" -> "".
std::string dir_name(const std::string& path);
// ".mp4" of "a/b/c.mp4"; "" when there is none (a leading dot is no extension).
std::string extension(const std::string& path);
// "c.tar.mp4" -> "c.tar" (the name without extension(name)).
std::string strip_extension(const std::string& name);

}  // namespace aerostab_common
