// atomic_file.hpp — write-to-temp-then-rename, so that a failed or
// interrupted write never leaves a file at the target that looks complete.
// The temporary file sits beside the target (same directory, so rename() is
// atomic) and keeps the target's extension (muxers choose the format by it).
// No exceptions: every call reports failure with false and a reason.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace aerostab_common {

// "dir/out.mp4" -> "dir/.out.mp4.tmp-<pid>.mp4".
std::string temp_path_for(const std::string& target);

// Writes `content` to a temporary file and renames it over `target`. On
// failure the temporary is removed, the target is untouched and `why` says what failed.
bool write_file_atomically(const std::string& target, const std::string& content, std::string& why);

// The same for content made in pieces: `produce` hands each piece to the
// sink it is given (which returns false once a write has failed) and returns
// false when it stopped early; the text never has to exist whole.
using PieceSink = std::function<bool(std::string_view)>;
bool write_file_atomically(const std::string& target, const std::function<bool(const PieceSink&)>& produce,
                           std::string& why);

// A temporary file that becomes `target` on commit() and is removed when it
// goes out of scope uncommitted (errors, exceptions). The caller writes
// temp() by whatever means (a muxer, a stream) and closes it before commit().
class PendingFile {
public:
    explicit PendingFile(std::string target);
    ~PendingFile();
    PendingFile(const PendingFile&) = delete;
    PendingFile& operator=(const PendingFile&) = delete;

    const std::string& target() const { return target_; }
    const std::string& temp() const { return temp_; }
    // Renames temp() to target(); false (with `why`) and the temp removed when it cannot.
    bool commit(std::string& why);
    // Removes temp() now (idempotent).
    void discard();

private:
    std::string target_, temp_;
    bool done_ = false;
};

}  // namespace aerostab_common
