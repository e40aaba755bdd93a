#include "mot_writer.hpp"

#include "failure.hpp"
#include "aerostab_common/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace aerohost {
namespace {

// Frame k's objects, one MOTChallenge line each, to `f`.
void write_frame(const Instance& inst, int64_t k, int32_t coords, std::vector<aerostab_object>& buf, FILE* f) {
    const aerostab_api& api = inst.api();
    size_t count = 0;
    inst.check(api.get_objects(inst.get(), k, coords, nullptr, 0, &count), "get_objects (frame " + std::to_string(k) + ")");
    if (count > buf.size()) buf.resize(count);
    if (count)
        inst.check(api.get_objects(inst.get(), k, coords, buf.data(), buf.size(), &count),
                   "get_objects (frame " + std::to_string(k) + ")");
    for (size_t i = 0; i < count; ++i) {
        const aerostab_object& b = buf[i];
        // MOTChallenge is 1-based: a box from the left edge of pixel column 0 has left = 1.
        std::fprintf(f, "%lld,%d,%.2f,%.2f,%.2f,%.2f,%.3f,-1,-1,-1\n", (long long)(k + 1), b.track_id, b.x + 1.0,
                     b.y + 1.0, b.w, b.h, b.confidence);
    }
}

}  // namespace

void write_tracks(const Options& o, const Instance& inst, int64_t frames) {
    aerostab_common::PendingFile file(o.tracks);  // removed unless committed
    FILE* f = std::fopen(file.temp().c_str(), "w");
    if (!f) runtime_error("cannot write tracks '" + o.tracks + "': " + std::strerror(errno));
    std::vector<aerostab_object> buf(16);
    const int32_t coords = o.tracks_stabilized ? AEROSTAB_COORDS_STABILIZED : AEROSTAB_COORDS_INPUT;
    try {
        for (int64_t k = 0; k < frames; ++k) write_frame(inst, k, coords, buf, f);
    } catch (...) {
        std::fclose(f);
        throw;
    }
    const bool bad = std::ferror(f) != 0;
    if (std::fclose(f) != 0 || bad) runtime_error("cannot write tracks '" + o.tracks + "' (disk full?)");
    std::string why;
    if (!file.commit(why)) runtime_error("cannot write tracks '" + o.tracks + "': " + why);
}

}  // namespace aerohost
