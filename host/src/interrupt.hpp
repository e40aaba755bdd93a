// interrupt.hpp — SIGINT/SIGTERM/SIGHUP and the output under construction.
// The first signal asks the frame loops to stop (check_interrupted() throws,
// and the temporary output is removed on the way out); a second one removes
// the temporary file from the handler and exits at once with 128+signal.
#pragma once

#include "aerostab_common/atomic_file.hpp"

#include <string>

namespace aerohost {

void install_signal_handlers();

// Throws Failure{128+signal} once a signal came.
void check_interrupted();

// The output video under construction: a temporary file beside the target
// (aerostab_common::PendingFile, removed unless committed), made known to
// the signal handler so that a second signal removes it too.
class PendingOutput {
public:
    explicit PendingOutput(const std::string& target);
    ~PendingOutput();
    PendingOutput(const PendingOutput&) = delete;
    PendingOutput& operator=(const PendingOutput&) = delete;

    const std::string& temp() const { return file_.temp(); }
    // Renames the temporary file to the target; throws Failure when it cannot.
    void commit();

private:
    aerostab_common::PendingFile file_;
};

}  // namespace aerohost
