// fuzz_params — the plugin's parameter strings: plugin::set_param
// (plugin/src/param_registry.cpp) on every parameter of the registry, and the
// C ABI's set_param/get_param over it (what aerohost -p and the frei0r adapter call).
// Input: byte 0 picks the parameter (index mod the table size; 255 = the rest
// is "name=value" with a free name), the rest is the value.
// Contract: set_param returns "" or a message and never throws; an accepted
// value reads back (get_param) as a text that is accepted again and reads
// back the same, inside the table's range, and the structs built from the
// settings (analysis_params, ...) build without throwing. The ABI agrees
// with set_param and hands the same value back.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "aerostab_plugin.h"
#include "fuzz_util.hpp"
#include "param_registry.hpp"

using namespace aerostab;

namespace {

const aerostab_api* abi() {
    static const aerostab_api* a = aerostab_get_api(AEROSTAB_ABI_VERSION);
    return a;
}

const aerostab_param_info* info_of(const std::string& name) {
    for (int i = 0; i < plugin::param_count(); ++i)
        if (name == plugin::param_info(i)->name) return plugin::param_info(i);
    return nullptr;
}

void check_range(const aerostab_param_info& p, const std::string& v) {
    if (p.type != AEROSTAB_PARAM_INT && p.type != AEROSTAB_PARAM_DOUBLE) return;
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end != '\0' || !(d >= p.min_value && d <= p.max_value))
        fuzz::finding("set_param stored '" + v + "' for " + p.name + ", outside its range");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    std::string name, value(reinterpret_cast<const char*>(data) + 1, size - 1);
    if (data[0] == 255) {
        const size_t eq = value.find('=');
        if (eq == std::string::npos) return 0;
        name = value.substr(0, eq);
        value = value.substr(eq + 1);
    } else {
        name = plugin::param_info(data[0] % plugin::param_count())->name;
    }
    try {
        plugin::Settings s;
        if (plugin::set_param(s, name, value).empty()) {
            const aerostab_param_info* p = info_of(name);
            if (!p) fuzz::finding("set_param accepted the unknown parameter '" + name + "'");
            std::string text, again;
            if (!plugin::get_param(s, name, text)) fuzz::finding("get_param does not know " + name);
            check_range(*p, text);
            if (!plugin::set_param(s, name, text).empty() || !plugin::get_param(s, name, again) || again != text)
                fuzz::finding("set_param does not read back its own value '" + text + "' for " + name);
            (void)s.analysis_params();
            (void)s.interpolation_flag();
            (void)plugin::analysis_settings(s);
        }
    } catch (const std::exception& e) {
        fuzz::unexpected("set_param", e);
    }

    // The C ABI sees C strings: the name and value end at the first NUL.
    const std::string cname = name.c_str(), cvalue = value.c_str();
    plugin::Settings cs;
    const bool accepted = plugin::set_param(cs, cname, cvalue).empty();
    aerostab_instance* inst = abi()->create();
    const aerostab_status st = abi()->set_param(inst, cname.c_str(), cvalue.c_str());
    if ((st == AEROSTAB_OK) != accepted) fuzz::finding("the ABI's set_param and the registry disagree on " + cname + "=" + cvalue);
    if (st != AEROSTAB_OK && std::strlen(abi()->last_error(inst)) == 0) fuzz::finding("set_param failed without a message");
    std::string stored;
    if (accepted && plugin::get_param(cs, cname, stored) && stored.size() < 4096) {
        char buf[4096];
        if (abi()->get_param(inst, cname.c_str(), buf, sizeof buf) != AEROSTAB_OK || stored != buf)
            fuzz::finding("get_param does not return the value set_param stored for " + cname);
    }
    abi()->destroy(inst);
    return 0;
}
