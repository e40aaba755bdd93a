#include "output_checks.hpp"

#include "failure.hpp"
#include "aerostab_common/atomic_file.hpp"
#include "aerostab_common/paths.hpp"
#include "aerostab_media/media.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace aerohost {

void check_output(const std::string& in, const std::string& out) {
    if (media::output_format_for(out).empty())
        usage_error("cannot tell an H.264-capable container format from the output name '" + out +
                    "' (use an extension such as .mp4, .mov or .mkv)");
    struct stat so, si;
    if (stat(out.c_str(), &so) == 0) {
        if (S_ISDIR(so.st_mode)) usage_error("output '" + out + "' is a directory");
        if (stat(in.c_str(), &si) == 0 && so.st_dev == si.st_dev && so.st_ino == si.st_ino)
            usage_error("output '" + out + "' is the input file");
    }
    const std::string temp = aerostab_common::temp_path_for(out);
    int fd = open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) {
        const int err = errno;
        std::string dir = aerostab_common::dir_name(out).empty() ? "." : aerostab_common::dir_name(out);
        if (dir.size() > 1 && dir.back() == '/') dir.pop_back();
        struct stat sd;
        if (err == ENOENT && stat(dir.c_str(), &sd) != 0)
            runtime_error("cannot write output '" + out + "': directory '" + dir + "' does not exist");
        runtime_error("cannot write output '" + out + "': cannot create a file in '" + dir + "': " +
                      std::strerror(err));
    }
    close(fd);
    unlink(temp.c_str());
}

void check_tracks_writable(const std::string& tracks) {
    aerostab_common::PendingFile probe(tracks);  // never committed: removed again
    FILE* f = std::fopen(probe.temp().c_str(), "w");
    if (!f) runtime_error("cannot write tracks '" + tracks + "': " + std::strerror(errno));
    std::fclose(f);
}

}  // namespace aerohost
