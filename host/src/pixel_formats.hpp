// pixel_formats.hpp — the media library's pixel formats in the ABI's terms:
// which planar formats a plugin takes as they are, and the ABI's name of a
// format aerohost hands over (anything not planar goes as packed BGR24).
#pragma once

#include "aerostab_plugin.h"
#include "aerostab_media/media.hpp"

#include <vector>

namespace aerohost {

aerostab_pixfmt abi_format(media::PixelFormat f);

// The planar formats the plugin's supports_pixfmt accepts (none without it).
std::vector<media::PixelFormat> planar_formats_taken(const aerostab_api& api);

}  // namespace aerohost
