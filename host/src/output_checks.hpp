// output_checks.hpp — before pass 1 (which may take hours): fail early when
// what the run will write cannot be created.
#pragma once

#include <string>

namespace aerohost {

// The output video `out`: a container for H.264 by its name, not a
// directory, not the input `in`, and its temporary file
// (aerostab_common::temp_path_for) can be created. Throws Failure (usage or runtime).
void check_output(const std::string& in, const std::string& out);

// The --tracks file: its temporary file can be created. Throws Failure (runtime).
void check_tracks_writable(const std::string& tracks);

}  // namespace aerohost
