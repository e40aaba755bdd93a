// aeroeval_cli.hpp — running the aeroeval binary from the CLI tests: a
// temporary directory per suite, the command's exit code and output.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "file_text.hpp"

namespace aeroeval_cli_test {

inline std::string samplePath(const std::string& name) { return std::string(AEROSTAB_SAMPLES_DIR) + "/" + name; }

struct CliResult {
    int code = -1;
    std::string out, err;
};

// A number after "key": in a JSON text (-1e300 if absent).
inline double jsonNumber(const std::string& json, const std::string& key) {
    const size_t k = json.find("\"" + key + "\":");
    if (k == std::string::npos) return -1e300;
    return std::strtod(json.c_str() + k + key.size() + 3, nullptr);
}

class AeroevalCli : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        char tmpl[] = "/tmp/aeroeval_cli_XXXXXX";
        ASSERT_NE(mkdtemp(tmpl), nullptr);
        dir_ = tmpl;
    }
    static void TearDownTestSuite() { std::system(("rm -rf '" + dir_ + "'").c_str()); }

    static std::string tmp(const std::string& name) { return dir_ + "/" + name; }

    // `env`: assignments put before the command (e.g. "PATH=/nowhere").
    static CliResult run(const std::string& args, const std::string& env = "") {
        const std::string o = tmp("stdout.txt"), e = tmp("stderr.txt");
        const std::string cmd = (env.empty() ? "" : "env " + env + " ") + std::string(AEROEVAL_BIN) + " " + args +
                                " >'" + o + "' 2>'" + e + "' </dev/null";
        const int st = std::system(cmd.c_str());
        CliResult r;
        r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
        r.out = read_text(o);
        r.err = read_text(e);
        return r;
    }

    inline static std::string dir_;
};

}  // namespace aeroeval_cli_test
