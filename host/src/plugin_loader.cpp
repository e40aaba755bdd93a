#include "plugin_loader.hpp"

#include "failure.hpp"
#include "pixel_formats.hpp"

#include <dlfcn.h>

#include <cstddef>
#include <cstring>

namespace aerohost {
namespace {

const char* status_name(aerostab_status s) {
    switch (s) {
    case AEROSTAB_OK: return "OK";
    case AEROSTAB_ERR_INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case AEROSTAB_ERR_STATE: return "STATE";
    case AEROSTAB_ERR_UNKNOWN_PARAM: return "UNKNOWN_PARAM";
    case AEROSTAB_ERR_BAD_VALUE: return "BAD_VALUE";
    case AEROSTAB_ERR_IO: return "IO";
    case AEROSTAB_ERR_LOG: return "LOG";
    case AEROSTAB_ERR_INTERNAL: return "INTERNAL";
    case AEROSTAB_ERR_WRONG_FRAME: return "WRONG_FRAME";
    }
    return "unknown status";
}

// The entry point's function table, for ABI version AEROSTAB_ABI_VERSION.
const aerostab_api* load_table(const std::string& path) {
    const std::string p = path.find('/') == std::string::npos ? "./" + path : path;
    dlerror();
    void* handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* e = dlerror();
        runtime_error("cannot load plugin '" + path + "': " + (e ? e : "dlopen failed"));
    }
    dlerror();
    void* sym = dlsym(handle, AEROSTAB_ENTRY_SYMBOL);
    if (!sym) {
        const char* e = dlerror();
        runtime_error("'" + path + "' is not an aerostab plugin: no symbol " AEROSTAB_ENTRY_SYMBOL " (" +
                      (e ? e : "dlsym failed") + ")");
    }
    auto entry = reinterpret_cast<aerostab_get_api_fn>(sym);
    const aerostab_api* api = entry(AEROSTAB_ABI_VERSION);
    if (!api)
        runtime_error("plugin '" + path + "' does not support ABI version " + std::to_string(AEROSTAB_ABI_VERSION) +
                      " (" AEROSTAB_ENTRY_SYMBOL
                      " returned NULL): the plugin and aerohost were built for different ABI versions");
    return api;
}

// The version, the size of the table and its mandatory entries.
void check_table(const std::string& path, const aerostab_api* api) {
    if (api->abi_version != AEROSTAB_ABI_VERSION)
        runtime_error("plugin '" + path + "' has ABI version " + std::to_string(api->abi_version) +
                      ", aerohost needs " + std::to_string(AEROSTAB_ABI_VERSION));
    // The table of the first release ends at get_objects; later members are optional.
    if (api->struct_size < offsetof(aerostab_api, get_objects))
        runtime_error("plugin '" + path + "' has a function table of " + std::to_string(api->struct_size) +
                      " bytes, aerohost needs " + std::to_string(offsetof(aerostab_api, get_objects)));
    const void* fns[] = {
        reinterpret_cast<const void*>(api->version_string), reinterpret_cast<const void*>(api->create),
        reinterpret_cast<const void*>(api->destroy),        reinterpret_cast<const void*>(api->param_count),
        reinterpret_cast<const void*>(api->param_info),     reinterpret_cast<const void*>(api->set_param),
        reinterpret_cast<const void*>(api->get_param),      reinterpret_cast<const void*>(api->begin_analysis),
        reinterpret_cast<const void*>(api->analyze_frame),  reinterpret_cast<const void*>(api->end_analysis),
        reinterpret_cast<const void*>(api->begin_render),   reinterpret_cast<const void*>(api->render_frame),
        reinterpret_cast<const void*>(api->end_render),     reinterpret_cast<const void*>(api->last_error)};
    for (const void* f : fns)
        if (!f) runtime_error("plugin '" + path + "' has an incomplete function table (a NULL entry)");
}

}  // namespace

Plugin::Plugin(const std::string& path) : path_(path) {
    api_ = load_table(path);
    check_table(path, api_);
}

std::vector<media::PixelFormat> Plugin::planar_formats() const { return planar_formats_taken(*api_); }

bool Plugin::has_param(const std::string& name) const {
    const int n = api_->param_count();
    for (int i = 0; i < n; ++i) {
        aerostab_param_info pi;
        std::memset(&pi, 0, sizeof pi);
        if (api_->param_info(i, &pi) == AEROSTAB_OK && pi.name && name == pi.name) return true;
    }
    return false;
}

Instance::Instance(const Plugin& plugin) : api_(plugin.api()) {
    inst_ = api_.create();
    if (!inst_) runtime_error("plugin '" + plugin.path() + "' could not create an instance: " + error_text(nullptr));
    if (AEROSTAB_API_HAS(&api_, set_host_flags)) api_.set_host_flags(inst_, AEROSTAB_HOST_SIZED_STRUCTS);  // our structs carry struct_size
}

std::string Instance::error_text(const aerostab_instance* i) const {
    const char* e = api_.last_error(i);
    return e && *e ? e : "(no message)";
}

void Instance::check(aerostab_status st, const std::string& call, int code) const {
    if (st == AEROSTAB_OK) return;
    throw Failure{code, "plugin failed in " + call + ": " + error_text(inst_) + " [" + status_name(st) + "]"};
}

void Instance::set_param(const std::string& name, const std::string& value, bool from_user) const {
    const aerostab_status st = api_.set_param(inst_, name.c_str(), value.c_str());
    if (st == AEROSTAB_OK) return;
    const std::string what = from_user ? "-p " + name + "=" + value : "parameter " + name + "=" + value;
    throw Failure{from_user ? 2 : 1, what + ": " + error_text(inst_) + " [" + status_name(st) + "]"};
}

}  // namespace aerohost
