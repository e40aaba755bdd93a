#include "param_list.hpp"

#include "failure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace aerohost {
namespace {

struct Row {
    std::string name, type, def, range, help;
};

std::string format_number(double v, bool integer) {
    char buf[64];
    if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
    if (integer) std::snprintf(buf, sizeof buf, "%.0f", v);
    else std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

Row describe(const aerostab_param_info& pi) {
    Row r;
    r.name = pi.name ? pi.name : "?";
    r.def = pi.default_value ? pi.default_value : "";
    if (r.def.empty()) r.def = "\"\"";
    r.help = pi.help ? pi.help : "";
    switch (pi.type) {
    case AEROSTAB_PARAM_INT:
        r.type = "int";
        r.range = format_number(pi.min_value, true) + ".." + format_number(pi.max_value, true);
        break;
    case AEROSTAB_PARAM_DOUBLE:
        r.type = "double";
        r.range = format_number(pi.min_value, false) + ".." + format_number(pi.max_value, false);
        break;
    case AEROSTAB_PARAM_BOOL:
        r.type = "bool";
        r.range = "0|1";
        break;
    case AEROSTAB_PARAM_ENUM:
        r.type = "enum";
        r.range = pi.choices ? pi.choices : "";
        break;
    case AEROSTAB_PARAM_STRING:
        r.type = "string";
        r.range = "-";
        break;
    default:
        r.type = "?";
        r.range = "-";
    }
    return r;
}

// Rows of one table, with a header row, in columns as wide as their widest cell.
void print_table(const std::vector<Row>& body) {
    std::vector<Row> rows{{"NAME", "TYPE", "DEFAULT", "RANGE/CHOICES", "HELP"}};
    rows.insert(rows.end(), body.begin(), body.end());
    size_t w[4] = {0, 0, 0, 0};
    for (const Row& r : rows) {
        w[0] = std::max(w[0], r.name.size());
        w[1] = std::max(w[1], r.type.size());
        w[2] = std::max(w[2], r.def.size());
        w[3] = std::max(w[3], r.range.size());
    }
    for (const Row& r : rows)
        std::printf("  %-*s  %-*s  %-*s  %-*s  %s\n", int(w[0]), r.name.c_str(), int(w[1]), r.type.c_str(), int(w[2]),
                    r.def.c_str(), int(w[3]), r.range.c_str(), r.help.c_str());
}

}  // namespace

void list_params(const Plugin& plugin, bool all) {
    const aerostab_api& api = plugin.api();
    const bool grouped = AEROSTAB_API_HAS(&api, param_group);
    std::vector<std::string> groups;                 // in order of first appearance
    std::vector<std::vector<Row>> by_group;
    const int n = api.param_count();
    for (int i = 0; i < n; ++i) {
        aerostab_param_info pi;
        std::memset(&pi, 0, sizeof pi);
        aerostab_status st = api.param_info(i, &pi);
        if (st != AEROSTAB_OK)
            runtime_error("plugin failed in param_info(" + std::to_string(i) + "): " + api.last_error(nullptr));
        const char* g = grouped ? api.param_group(i) : nullptr;
        const std::string group = g ? g : "";
        const size_t at = static_cast<size_t>(std::find(groups.begin(), groups.end(), group) - groups.begin());
        if (at == groups.size()) {
            groups.push_back(group);
            by_group.emplace_back();
        }
        by_group[at].push_back(describe(pi));
    }
    std::printf("Parameters of %s (%s):\n", plugin.path().c_str(), api.version_string ? api.version_string() : "");
    const auto common = std::find(groups.begin(), groups.end(), "common");
    if (!grouped || (all && groups.size() == 1)) {
        print_table(by_group.empty() ? std::vector<Row>{} : by_group[0]);
    } else if (!all && common != groups.end()) {
        const size_t c = static_cast<size_t>(common - groups.begin());
        print_table(by_group[c]);
        std::printf("%d more in %zu groups: aerohost -f %s --list-params all\n", n - static_cast<int>(by_group[c].size()),
                    groups.size() - 1, plugin.path().c_str());
    } else {
        for (size_t g = 0; g < groups.size(); ++g) {
            std::printf("[%s]\n", groups[g].empty() ? "other" : groups[g].c_str());
            print_table(by_group[g]);
        }
    }
    std::printf("Set with -p NAME=VALUE. aerohost sets \"log\" itself (see --log).\n");
}

}  // namespace aerohost
