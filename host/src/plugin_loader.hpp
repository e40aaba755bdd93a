// plugin_loader.hpp — the plugin as aerohost sees it: a shared library
// dlopen()ed and checked against the C ABI (aerostab_plugin.h, the only
// thing aerohost knows of it), and one instance of its filter. Every failed
// check or call becomes a Failure that names the plugin or the call.
#pragma once

#include "aerostab_plugin.h"
#include "aerostab_media/media.hpp"

#include <string>
#include <vector>

namespace aerohost {

// The plugin library. It is never dlclose()d: a plugin built on OpenCV may
// leave thread pools and TLS destructors behind that must not outlive its code.
class Plugin {
public:
    // A path without '/' is taken from the current directory.
    explicit Plugin(const std::string& path);
    const aerostab_api& api() const { return *api_; }
    const std::string& path() const { return path_; }
    bool has_get_objects() const { return AEROSTAB_API_HAS(api_, get_objects); }
    // The planar formats of the media library that the plugin takes (none
    // for a plugin without supports_pixfmt: packed BGR24 only).
    std::vector<media::PixelFormat> planar_formats() const;
    bool has_param(const std::string& name) const;

private:
    std::string path_;
    const aerostab_api* api_ = nullptr;
};

class Instance {
public:
    explicit Instance(const Plugin& plugin);
    ~Instance() { api_.destroy(inst_); }
    Instance(const Instance&) = delete;
    Instance& operator=(const Instance&) = delete;

    aerostab_instance* get() const { return inst_; }
    const aerostab_api& api() const { return api_; }
    std::string error_text(const aerostab_instance* i) const;
    // Turns a failed call into a Failure naming the call.
    void check(aerostab_status st, const std::string& call, int code = 1) const;
    // A parameter from the user (-p) fails with a usage error, one aerohost sets with a runtime error.
    void set_param(const std::string& name, const std::string& value, bool from_user) const;

private:
    const aerostab_api& api_;
    aerostab_instance* inst_ = nullptr;
};

}  // namespace aerohost
