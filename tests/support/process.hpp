// process.hpp — running a program under test (aerohost, ffmpeg, ...) from a
// test: fork + exec with stdin from /dev/null and a 100 s alarm, so that a
// hanging program fails its test instead of hanging the suite.
#pragma once

#include <cerrno>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace test_support {

// In the child: cwd, stdin, the file-size limit, the alarm, then exec. Never returns.
[[noreturn]] inline void exec_child(const std::vector<std::string>& args, const std::string& cwd, int out_fd, int err_fd,
                                    rlim_t fsize_limit) {
    if (!cwd.empty() && chdir(cwd.c_str()) != 0) _exit(126);
    const int in = open("/dev/null", O_RDONLY);
    if (in < 0 || out_fd < 0 || err_fd < 0) _exit(126);
    dup2(in, 0);
    dup2(out_fd, 1);
    dup2(err_fd, 2);
    if (fsize_limit > 0) {
        struct rlimit rl = {fsize_limit, fsize_limit};
        if (setrlimit(RLIMIT_FSIZE, &rl) != 0) _exit(126);
    }
    alarm(100);  // never hang the suite
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    _exit(127);
}

// Starts `args` with stdout and stderr going to the two files; `cwd` empty = inherit.
inline pid_t spawn_process(const std::vector<std::string>& args, const std::string& cwd, const std::string& out_file,
                           const std::string& err_file) {
    const pid_t pid = fork();
    if (pid == 0)
        exec_child(args, cwd, open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644),
                   open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 0);
    return pid;
}

// Exit status, 128 + signal when killed, -1 when it cannot be had.
inline int wait_code(pid_t pid) {
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) return -1;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return -1;
}

struct MergedRun {
    int code = -1;    // exit status, or 128+signal
    std::string out;  // stdout and stderr, interleaved
};

// Runs `args` to the end with stdout and stderr through one pipe (a file
// would fall under the child's file-size limit too). fsize_limit > 0:
// RLIMIT_FSIZE of the child, in bytes; SIGXFSZ stays at its default.
inline MergedRun run_merged(const std::vector<std::string>& args, const std::string& cwd = "", rlim_t fsize_limit = 0) {
    MergedRun r;
    int fds[2];
    if (pipe(fds) != 0) return r;
    const pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        exec_child(args, cwd, fds[1], fds[1], fsize_limit);
    }
    close(fds[1]);
    char buf[4096];
    for (;;) {
        const ssize_t k = read(fds[0], buf, sizeof buf);
        if (k > 0) r.out.append(buf, size_t(k));
        else if (k == 0 || errno != EINTR) break;
    }
    close(fds[0]);
    r.code = wait_code(pid);
    return r;
}

}  // namespace test_support
