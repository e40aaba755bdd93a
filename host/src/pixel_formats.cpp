#include "pixel_formats.hpp"

#include <utility>

namespace aerohost {
namespace {

// media's planar formats and the ABI's.
const std::pair<media::PixelFormat, aerostab_pixfmt> kPlanar[] = {
    {media::PixelFormat::YUV420P, AEROSTAB_PIX_YUV420P},     {media::PixelFormat::YUV422P, AEROSTAB_PIX_YUV422P},
    {media::PixelFormat::YUV444P, AEROSTAB_PIX_YUV444P},     {media::PixelFormat::YUV420P10, AEROSTAB_PIX_YUV420P10},
    {media::PixelFormat::YUV422P10, AEROSTAB_PIX_YUV422P10}, {media::PixelFormat::YUV444P10, AEROSTAB_PIX_YUV444P10},
};

}  // namespace

aerostab_pixfmt abi_format(media::PixelFormat f) {
    for (const auto& p : kPlanar)
        if (p.first == f) return p.second;
    return AEROSTAB_PIX_BGR24;
}

std::vector<media::PixelFormat> planar_formats_taken(const aerostab_api& api) {
    std::vector<media::PixelFormat> r;
    if (!AEROSTAB_API_HAS(&api, supports_pixfmt)) return r;
    for (const auto& p : kPlanar)
        if (api.supports_pixfmt(p.second)) r.push_back(p.first);
    return r;
}

}  // namespace aerohost
