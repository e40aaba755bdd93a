// fuzz_params — the plugin's parameter strings: plugin::set_value
// (plugin/src/params.cpp) on every parameter of the table, and the C ABI's
// set_param/get_param over it (what aerohost -p and the frei0r adapter call).
// Input: byte 0 picks the parameter (index mod the table size; 255 = the rest
// is "name=value" with a free name), the rest is the value.
// Contract: set_value returns "" or a message and never throws; an accepted
// value is stored in canonical form, the canonical form is accepted again
// unchanged, it lies inside the table's range, and the structs built from the
// values (analysis_params, render_params, ...) build without throwing. The
// ABI agrees with set_value and hands the canonical value back.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>

#include "aerostab_plugin.h"
#include "fuzz_util.hpp"
#include "params.hpp"

using namespace aerostab;

namespace {

const aerostab_api* abi() {
    static const aerostab_api* a = aerostab_get_api(AEROSTAB_ABI_VERSION);
    return a;
}

void check_canonical(const aerostab_param_info& p, const std::string& v) {
    if (p.type != AEROSTAB_PARAM_INT && p.type != AEROSTAB_PARAM_DOUBLE) return;
    // strtod is enough here: the canonical text is what the user typed, already checked.
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end != '\0' || !(d >= p.min_value && d <= p.max_value))
        fuzz::finding("set_value stored '" + v + "' for " + p.name + ", outside its range");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    int count = 0;
    const aerostab_param_info* table = plugin::param_table(&count);
    std::string name, value(reinterpret_cast<const char*>(data) + 1, size - 1);
    if (data[0] == 255) {
        const size_t eq = value.find('=');
        if (eq == std::string::npos) return 0;
        name = value.substr(0, eq);
        value = value.substr(eq + 1);
    } else {
        name = table[data[0] % count].name;
    }
    std::map<std::string, std::string> values = plugin::default_values();
    std::string err;
    try {
        err = plugin::set_value(values, name, value);
        if (err.empty()) {
            const aerostab_param_info* p = plugin::find_param(name);
            if (!p) fuzz::finding("set_value accepted the unknown parameter '" + name + "'");
            const std::string canonical = values.at(name);
            check_canonical(*p, canonical);
            if (!plugin::set_value(values, name, canonical).empty() || values.at(name) != canonical)
                fuzz::finding("set_value does not accept its own canonical value '" + canonical + "' for " + name);
            (void)plugin::analysis_params(values);
            (void)plugin::render_params(values);
            (void)plugin::object_params(values);
            (void)plugin::interpolation(values);
        }
    } catch (const std::exception& e) {
        fuzz::unexpected("set_value", e);
    }

    // The C ABI sees C strings: the name and value end at the first NUL.
    const std::string cname = name.c_str(), cvalue = value.c_str();
    std::map<std::string, std::string> cvalues = plugin::default_values();
    const bool accepted = plugin::set_value(cvalues, cname, cvalue).empty();
    aerostab_instance* inst = abi()->create();
    const aerostab_status s = abi()->set_param(inst, cname.c_str(), cvalue.c_str());
    if ((s == AEROSTAB_OK) != accepted) fuzz::finding("set_param and set_value disagree on " + cname + "=" + cvalue);
    if (s != AEROSTAB_OK && std::strlen(abi()->last_error(inst)) == 0) fuzz::finding("set_param failed without a message");
    if (accepted) {
        char buf[4096];
        if (cvalues.at(cname).size() < sizeof buf) {
            if (abi()->get_param(inst, cname.c_str(), buf, sizeof buf) != AEROSTAB_OK || cvalues.at(cname) != buf)
                fuzz::finding("get_param does not return the value set_param stored for " + cname);
        }
    }
    abi()->destroy(inst);
    return 0;
}
