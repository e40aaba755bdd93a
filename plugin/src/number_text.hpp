// number_text.hpp — numbers in the plugin's messages: the shortest text that
// reads back as the same double, independent of the locale (unlike printf).
#pragma once

#include <charconv>
#include <string>

namespace aerostab::plugin {

inline std::string number_text(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

}  // namespace aerostab::plugin
