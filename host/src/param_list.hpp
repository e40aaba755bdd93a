// param_list.hpp — aerohost --list-params: the plugin's parameters (from
// param_count/param_info) as a table on stdout. With the plugin's param_group,
// the "common" few by default and every group with `all`; without it, all
// parameters in one table.
#pragma once

#include "plugin_loader.hpp"

namespace aerohost {

void list_params(const Plugin& plugin, bool all);

}  // namespace aerohost
