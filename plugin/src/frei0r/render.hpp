// render.hpp — pass 2 of one instance: the log's render plan through the ABI,
// each frame found by its time (find_frame). It never draws garbage: a
// missing or unreadable log, a log for another frame size, a time outside
// the log's frames, or a frame the plugin finds unlike the one analysed
// (ERR_WRONG_FRAME, from the log's fingerprints) gives the input frame
// unchanged and one stderr message. Hosts set every parameter before every
// frame: the plan is made again only when a render setting, the log path or
// the log file itself changed.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

#include "aerostab_plugin.h"

namespace aerostab::frei0r {

// What identifies the log file's contents without reading it.
struct FileStamp {
    bool exists = false;
    int error = 0;  // errno of stat() when !exists
    dev_t dev = 0;
    ino_t ino = 0;
    off_t size = 0;
    int64_t mtime_ns = 0;
    bool operator==(const FileStamp& o) const {
        return exists == o.exists && error == o.error && dev == o.dev && ino == o.ino && size == o.size &&
               mtime_ns == o.mtime_ns;
    }
};

FileStamp stamp_of(const std::string& path);

struct Renderer {
    aerostab_instance* abi = nullptr;
    bool loaded = false;   // a load was attempted for (key, stamp)
    std::string error;     // why frames pass through unchanged ("" = ready)
    std::string key;       // log path + ABI params of the current plan
    FileStamp stamp;
    bool counted = false;   // the log numbers frames by arrival (no usable host times in pass 1)
    bool verified = false;  // a frame rendered (matched its fingerprint, when the log has them)
    int64_t rendered = 0, unchanged = 0;
    int64_t arrivals = 0;  // frames seen, for logs that number frames by arrival
    std::vector<uint8_t> scratch;

    Renderer() = default;
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;
    ~Renderer();
};

}  // namespace aerostab::frei0r
