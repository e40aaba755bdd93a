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
    PendingFile f(target);
    std::FILE* out = std::fopen(f.temp().c_str(), "wb");
    if (!out) {
        why = std::strerror(errno);
        return false;
    }
    const bool written = std::fwrite(content.data(), 1, content.size(), out) == content.size();
    const int werr = errno;
    const bool closed = std::fclose(out) == 0;
    if (!written || !closed) {
        why = std::strerror(written ? errno : werr);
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
