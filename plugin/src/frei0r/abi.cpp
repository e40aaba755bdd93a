#include "abi.hpp"

namespace aerostab::frei0r {

const aerostab_api* api() {
    static const aerostab_api* const a = [] {
        const aerostab_api* t = aerostab_get_api(AEROSTAB_ABI_VERSION);
        const bool complete = t && AEROSTAB_API_HAS(t, set_host_flags) && AEROSTAB_API_HAS(t, find_frame) &&
                              AEROSTAB_API_HAS(t, add_log_comment);
        return complete ? t : nullptr;
    }();
    return a;
}

aerostab_instance* create_instance() {
    const aerostab_api* a = api();
    aerostab_instance* inst = a ? a->create() : nullptr;
    if (inst && a->set_host_flags(inst, AEROSTAB_HOST_SIZED_STRUCTS) != AEROSTAB_OK) {
        a->destroy(inst);
        return nullptr;
    }
    return inst;
}

aerostab_stream_info rgba_stream(int width, int height, int32_t times) {
    aerostab_stream_info info{};
    info.width = width;
    info.height = height;
    info.pixfmt = AEROSTAB_PIX_RGBA32;
    info.frame_count = -1;  // frei0r never says how many frames come
    info.struct_size = sizeof info;
    info.times = times;
    return info;
}

aerostab_frame rgba_frame(int width, int height, const uint8_t* pixels, int64_t index, double time) {
    aerostab_frame f{};
    f.width = width;
    f.height = height;
    f.stride = width * 4;
    f.pixfmt = AEROSTAB_PIX_RGBA32;
    f.data = pixels;
    f.index = index;
    f.timestamp = time;
    f.struct_size = sizeof f;
    return f;
}

std::string read_param(aerostab_instance* inst, const char* name) {
    char buf[64];
    return api()->get_param(inst, name, buf, sizeof buf) == AEROSTAB_OK ? std::string(buf) : std::string();
}

}  // namespace aerostab::frei0r
