// instance.hpp — one frei0r filter instance (f0r_construct .. f0r_destruct):
// its settings and its part in pass 1 (a shared analysis session) or pass 2
// (its own renderer).
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>

#include "analysis_session.hpp"
#include "params.hpp"
#include "render.hpp"

namespace aerostab::frei0r {

struct Instance {
    int width = 0, height = 0;
    Settings settings;
    std::string filename_buf;  // what f0r_get_param_value hands out
    std::shared_ptr<Session> session;
    std::string session_path;
    Renderer render;
};

inline void pass_through(const uint32_t* in, uint32_t* out, int w, int h) {
    if (in != out) std::memcpy(out, in, static_cast<size_t>(w) * h * 4);
}

// Pass 1: the frame goes to the shared analysis of its log, and out unchanged.
void update_analyze(Instance& in, double time, const uint32_t* src, uint32_t* dst);
// Pass 2: the frame rendered from the log, or unchanged with the reason on stderr.
void update_render(Instance& in, double host_time, const uint32_t* src, uint32_t* dst);

}  // namespace aerostab::frei0r
