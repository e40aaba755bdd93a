#include "compare/shell.hpp"

#include "aerostab_common/paths.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits.h>
#include <sstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace aeroeval::cli {
namespace {

// The directory part as stat() and mkdir() take it: no trailing '/', "." for a bare name.
std::string parentDir(const std::string& p) {
    std::string d = aerostab_common::dir_name(p);
    if (d.empty()) return ".";
    d.pop_back();
    return d;
}

}  // namespace

std::vector<std::string> splitList(const std::string& s) {
    std::vector<std::string> out;
    std::string cur;
    std::stringstream ss(s);
    while (std::getline(ss, cur, ','))
        if (!cur.empty()) out.push_back(cur);
    return out;
}

bool isDir(const std::string& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool isFile(const std::string& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool mkdirs(const std::string& p) {
    if (p.empty() || isDir(p)) return true;
    const std::string parent = parentDir(p);
    if (!mkdirs(parent) && parent != p) return false;
    return ::mkdir(p.c_str(), 0777) == 0 || isDir(p);
}

std::string selfDir() {
    char buf[PATH_MAX];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return ".";
    buf[n] = 0;
    return parentDir(buf);
}

std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

void replaceAll(std::string& s, const std::string& from, const std::string& to) {
    for (size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
}

int runLogged(const std::string& cmd, const std::string& log) {
    const std::string full = "( " + cmd + " ) </dev/null >" + quote(log) + " 2>&1";
    const int st = std::system(full.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

bool commandOutputHas(const std::string& cmd, const std::string& needle) {
    FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return false;
    std::string out;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    ::pclose(p);
    return out.find(needle) != std::string::npos;
}

std::string logTail(const std::string& path, size_t max_chars) {
    std::ifstream f(path);
    std::stringstream s;
    s << f.rdbuf();
    std::string t = s.str();
    while (!t.empty() && (t.back() == '\n' || t.back() == '\r' || t.back() == ' ')) t.pop_back();
    if (t.size() > max_chars) t = "..." + t.substr(t.size() - max_chars);
    for (char& c : t)
        if (c == '\n' || c == '\r' || c == '|') c = ' ';
    return t;
}

}  // namespace aeroeval::cli
