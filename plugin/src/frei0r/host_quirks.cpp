#include "host_quirks.hpp"

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace aerostab::frei0r {

const char* string_param(f0r_param_t param) {
    if (!param) return "";
    uintptr_t word = 0;
    std::memcpy(&word, param, sizeof word);
#if UINTPTR_MAX > 0xffffffffu
    // A real pointer on a 64-bit Linux host has its top 17 bits clear; 8 bytes
    // of text of a path of 7 or more characters do not.
    if ((word >> 47) != 0) return static_cast<const char*>(param);
#endif
    const char* s = reinterpret_cast<const char*>(word);
    return s ? s : "";
}

bool ffmpeg_pads_rows(int width) {
    // Nothing sensible can be analysed or rendered from sheared frames, so the
    // filter says so and passes them on.
    static const bool is_ffmpeg = std::string_view(program_invocation_short_name).rfind("ffmpeg", 0) == 0;
    return is_ffmpeg && width % 16 != 0;
}

}  // namespace aerostab::frei0r
