// shell.hpp — what `aeroeval compare` needs from the shell and the file
// system: running a system's command with its output in a log, probing what
// a tool offers, and the few directory helpers.
#pragma once

#include <string>
#include <vector>

namespace aeroeval::cli {

// "a,,b" -> {"a", "b"}.
std::vector<std::string> splitList(const std::string& s);

bool isDir(const std::string& p);
bool isFile(const std::string& p);
// Creates p and its parents; true if p is a directory afterwards.
bool mkdirs(const std::string& p);
// The directory of this executable (".", if /proc does not say).
std::string selfDir();

// s in single quotes for /bin/sh.
std::string quote(const std::string& s);
void replaceAll(std::string& s, const std::string& from, const std::string& to);

// Runs a shell command, its output to `log`; returns the exit status (-1 if killed).
int runLogged(const std::string& cmd, const std::string& log);
// Whether the command's output (stdout and stderr) contains `needle`.
bool commandOutputHas(const std::string& cmd, const std::string& needle);
// The end of a log on one line (for a table cell): at most max_chars, no '|'.
std::string logTail(const std::string& path, size_t max_chars = 300);

}  // namespace aeroeval::cli
