#include "input.hpp"

#include "failure.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace aerohost {

void check_input(const std::string& in) {
    struct stat sb;
    if (stat(in.c_str(), &sb) != 0) {
        if (errno == ENOENT) runtime_error("input '" + in + "' does not exist");
        runtime_error("cannot read input '" + in + "': " + std::strerror(errno));
    }
    if (S_ISDIR(sb.st_mode)) runtime_error("input '" + in + "' is a directory");
    if (S_ISREG(sb.st_mode) && sb.st_size == 0) runtime_error("input '" + in + "' is empty (0 bytes)");
    if (access(in.c_str(), R_OK) != 0) runtime_error("cannot read input '" + in + "': " + std::strerror(errno));
}

std::unique_ptr<media::VideoReader> open_input(const std::string& in, const std::vector<media::PixelFormat>& planar) {
    std::unique_ptr<media::VideoReader> r;
    try {
        r.reset(new media::VideoReader(in, media::PixelFormat::BGR24, planar));
    } catch (const media::Error& e) {
        runtime_error(e.what());
    }
    const media::VideoInfo& vi = r->info();
    if (vi.still_image)
        runtime_error("'" + in + "' is a still image (" + vi.codec_name + ", read by the " + vi.format_name +
                      " demuxer), not a video");
    return r;
}

}  // namespace aerohost
