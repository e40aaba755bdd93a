// abi.hpp — the filter's only way into aerostab: the C ABI of
// aerostab_plugin.h, taken from aerostab_get_api() of the same module, and
// the RGBA frames and streams frei0r hands over, described for it.
#pragma once

#include <cstdint>
#include <string>

#include "aerostab_plugin.h"

namespace aerostab::frei0r {

// The function table, or NULL when it lacks a call the filter needs.
const aerostab_api* api();

// A new ABI instance that knows this host sets struct_size; NULL on failure.
aerostab_instance* create_instance();

aerostab_stream_info rgba_stream(int width, int height, int32_t times);
aerostab_frame rgba_frame(int width, int height, const uint8_t* pixels, int64_t index, double time);

// A read-only text value of get_param ("" when it has none).
std::string read_param(aerostab_instance* inst, const char* name);

}  // namespace aerostab::frei0r
