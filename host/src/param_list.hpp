// param_list.hpp — aerohost --list-params: the plugin's parameters (from
// param_count/param_info) as a table on stdout.
#pragma once

#include "plugin_loader.hpp"

namespace aerohost {

void list_params(const Plugin& plugin);

}  // namespace aerohost
