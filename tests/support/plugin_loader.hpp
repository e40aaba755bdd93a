// plugin_loader.hpp — the plugin under test, loaded the way a host loads it
// (dlopen + the entry symbol), once per test binary.
#pragma once

#include <dlfcn.h>

#include "aerostab_plugin.h"

// NULL when the plugin cannot be loaded or its ABI differs.
inline const aerostab_api* load() {
    static void* handle = dlopen(AEROSTAB_PLUGIN_PATH, RTLD_NOW | RTLD_LOCAL);
    if (!handle) return nullptr;
    auto entry = reinterpret_cast<aerostab_get_api_fn>(dlsym(handle, AEROSTAB_ENTRY_SYMBOL));
    return entry ? entry(AEROSTAB_ABI_VERSION) : nullptr;
}
