#include "aerostab_common/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

#include <unistd.h>

#include "aerostab_common/paths.hpp"

namespace aerostab_common {

std::string temp_path_for(const std::string& target) {
    // Hidden, beside the target, with its extension last.
    return dir_name(target) + "." + base_name(target) + ".tmp-" + std::to_string(::getpid()) + extension(target);
}

bool write_file_atomically(const std::string& target, const std::string& content, std::string& why) {
    return write_file_atomically(target, [&](const PieceSink& sink) { return sink(content); }, why);
}

bool write_file_atomically(const std::string& target, const std::function<bool(const PieceSink&)>& produce,
                           std::string& why) {
    PendingFile f(target);
    std::FILE* out = std::fopen(f.temp().c_str(), "wb");
    if (!out) {
        why = std::strerror(errno);
        return false;
    }
    int err = 0;  // the first failed write's errno
    const bool written = produce([&](std::string_view piece) {
        if (std::fwrite(piece.data(), 1, piece.size(), out) == piece.size()) return true;
        err = errno != 0 ? errno : EIO;
        return false;
    });
    if (std::fclose(out) != 0 && err == 0) err = errno != 0 ? errno : EIO;
    if (!written || err != 0) {
        why = std::strerror(err != 0 ? err : EIO);
        return false;
    }
    return f.commit(why);
}

PendingFile::PendingFile(std::string target) : target_(std::move(target)), temp_(temp_path_for(target_)) {}

PendingFile::~PendingFile() { discard(); }

bool PendingFile::commit(std::string& why) {
    if (done_) {
        why = "already committed or discarded";
        return false;
    }
    if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
        why = std::strerror(errno);
        discard();
        return false;
    }
    done_ = true;
    return true;
}

void PendingFile::discard() {
    if (done_) return;
    std::remove(temp_.c_str());
    done_ = true;
}

}  // namespace aerostab_common
