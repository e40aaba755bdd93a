#include "json.hpp"

#include "video_io.hpp"

#include <fstream>

namespace aeroeval::cli {

void writeJson(const JsonObject& j, const std::string& path) {
    const std::string text = j.str();
    if (path == "-") {
        std::fputs(text.c_str(), stdout);
        return;
    }
    std::ofstream f(path);
    f << text;
    if (!f) throw InputError("cannot write JSON '" + path + "'");
}

}  // namespace aeroeval::cli
