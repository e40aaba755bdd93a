// json.hpp — a flat JSON object writer for aeroeval's machine-readable figures.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace aeroeval::cli {

class JsonObject {
public:
    JsonObject& add(const std::string& key, double v, int digits = 6) {
        if (!std::isfinite(v)) return raw(key, "null");
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.*g", digits, v);
        return raw(key, buf);
    }
    JsonObject& add(const std::string& key, int v) { return raw(key, std::to_string(v)); }
    JsonObject& add(const std::string& key, long long v) { return raw(key, std::to_string(v)); }
    JsonObject& add(const std::string& key, bool v) { return raw(key, v ? "true" : "false"); }
    JsonObject& add(const std::string& key, const std::string& v) { return raw(key, quote(v)); }
    JsonObject& add(const std::string& key, const char* v) { return raw(key, quote(v)); }
    JsonObject& raw(const std::string& key, const std::string& json) {
        items_.emplace_back(key, json);
        return *this;
    }
    std::string str() const {
        std::string s = "{\n";
        for (size_t i = 0; i < items_.size(); ++i)
            s += "  " + quote(items_[i].first) + ": " + items_[i].second + (i + 1 < items_.size() ? ",\n" : "\n");
        return s + "}\n";
    }
    static std::string quote(const std::string& v) {
        std::string s = "\"";
        for (unsigned char c : v) {
            if (c == '"' || c == '\\') {
                s += '\\';
                s += char(c);
            } else if (c < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", c);
                s += buf;
            } else {
                s += char(c);
            }
        }
        return s + "\"";
    }

private:
    std::vector<std::pair<std::string, std::string>> items_;
};

// Writes j to `path`, or to stdout for "-" (json.cpp); throws InputError.
void writeJson(const JsonObject& j, const std::string& path);

}  // namespace aeroeval::cli
