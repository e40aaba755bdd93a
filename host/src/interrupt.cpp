#include "interrupt.hpp"

#include "failure.hpp"

#include <signal.h>
#include <unistd.h>

#include <cstring>

namespace aerohost {
namespace {

volatile sig_atomic_t g_signal = 0;
// The temporary output, for the handler (which may call only async-signal-safe functions).
char g_temp_path[4096] = "";

extern "C" void on_signal(int sig) {
    if (g_signal) {
        if (g_temp_path[0]) unlink(g_temp_path);
        _exit(128 + sig);
    }
    g_signal = sig;
}

}  // namespace

void install_signal_handlers() {
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGHUP, &sa, nullptr);
    // Past a file size limit (ulimit -f) a write fails with EFBIG instead of
    // killing us, so the failure is reported and the temporary file removed.
    signal(SIGXFSZ, SIG_IGN);
}

void check_interrupted() {
    if (g_signal) throw Failure{128 + int(g_signal), std::string("interrupted by signal ") + std::to_string(g_signal)};
}

PendingOutput::PendingOutput(const std::string& target) : file_(target) {
    if (temp().size() < sizeof g_temp_path) std::strcpy(g_temp_path, temp().c_str());
}

PendingOutput::~PendingOutput() { g_temp_path[0] = '\0'; }  // then file_ removes the file unless committed

void PendingOutput::commit() {
    std::string why;
    if (!file_.commit(why))
        runtime_error("cannot rename '" + temp() + "' to '" + file_.target() + "': " + why);
    g_temp_path[0] = '\0';
}

}  // namespace aerohost
