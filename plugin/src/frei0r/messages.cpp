#include "messages.hpp"

#include <cstdlib>
#include <cstring>
#include <set>

namespace aerostab::frei0r {

std::mutex& message_mutex() {
    static std::mutex m;
    return m;
}

void report(const std::string& key, const std::string& message) {
    static std::set<std::string> reported;
    std::lock_guard<std::mutex> lock(message_mutex());
    if (!key.empty() && !reported.insert(key).second) return;
    std::fprintf(stderr, "aerostab (frei0r): %s\n", message.c_str());
    std::fflush(stderr);
}

bool tracing() {
    static const bool on = [] {
        const char* v = std::getenv("AEROSTAB_FREI0R_TRACE");
        return v && *v && std::strcmp(v, "0") != 0;
    }();
    return on;
}

}  // namespace aerostab::frei0r
