// common/: path helpers and write-to-temp-then-rename.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "aerostab_common/atomic_file.hpp"
#include "aerostab_common/paths.hpp"
#include "file_text.hpp"

using namespace aerostab_common;

namespace {

std::string make_dir() {
    char tmpl[] = "/tmp/aerostab_common_XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    EXPECT_NE(d, nullptr);
    return d ? std::string(d) : std::string("/tmp");
}

int entries(const std::string& dir) {
    int n = 0;
    if (DIR* d = ::opendir(dir.c_str())) {
        while (dirent* e = ::readdir(d))
            if (std::string(e->d_name) != "." && std::string(e->d_name) != "..") ++n;
        ::closedir(d);
    }
    return n;
}

}  // namespace

TEST(Paths, SplitNames) {
    EXPECT_EQ(base_name("a/b/c.mp4"), "c.mp4");
    EXPECT_EQ(base_name("c.mp4"), "c.mp4");
    EXPECT_EQ(dir_name("a/b/c.mp4"), "a/b/");
    EXPECT_EQ(dir_name("c.mp4"), "");
    EXPECT_EQ(extension("a.b/c.tar.mp4"), ".mp4");
    EXPECT_EQ(extension("a.b/c"), "");
    EXPECT_EQ(extension(".hidden"), "");
    EXPECT_EQ(strip_extension("c.tar.mp4"), "c.tar");
    EXPECT_EQ(strip_extension("c"), "c");
}

TEST(AtomicFile, TempIsBesideTargetWithItsExtension) {
    const std::string t = temp_path_for("out/x.mp4");
    EXPECT_EQ(t.rfind("out/.x.mp4.tmp-", 0), 0u) << t;
    EXPECT_EQ(extension(t), ".mp4");
}

TEST(AtomicFile, WritesWholeFileAndLeavesNoTemp) {
    const std::string dir = make_dir();
    std::string why;
    ASSERT_TRUE(write_file_atomically(dir + "/log.txt", "hello\n", why)) << why;
    EXPECT_EQ(read_text(dir + "/log.txt"), "hello\n");
    EXPECT_EQ(entries(dir), 1);
    std::remove((dir + "/log.txt").c_str());
    ::rmdir(dir.c_str());
}

TEST(AtomicFile, FailedWriteLeavesTargetUntouched) {
    const std::string dir = make_dir();
    std::string why;
    EXPECT_FALSE(write_file_atomically(dir + "/missing/log.txt", "x", why));
    EXPECT_FALSE(why.empty());
    // A directory where the target should be: the rename fails, the temp goes.
    ASSERT_EQ(::mkdir((dir + "/busy").c_str(), 0755), 0);
    ASSERT_EQ(::mkdir((dir + "/busy/inner").c_str(), 0755), 0);
    EXPECT_FALSE(write_file_atomically(dir + "/busy", "x", why));
    EXPECT_EQ(entries(dir), 1);  // only busy/
    ::rmdir((dir + "/busy/inner").c_str());
    ::rmdir((dir + "/busy").c_str());
    ::rmdir(dir.c_str());
}

TEST(AtomicFile, PendingFileRemovedUnlessCommitted) {
    const std::string dir = make_dir();
    {
        PendingFile f(dir + "/v.mp4");
        std::ofstream(f.temp()) << "partial";
        EXPECT_EQ(entries(dir), 1);
    }
    EXPECT_EQ(entries(dir), 0);  // scope left uncommitted: nothing looks like output
    {
        PendingFile f(dir + "/v.mp4");
        std::ofstream(f.temp()) << "whole";
        std::string why;
        ASSERT_TRUE(f.commit(why)) << why;
    }
    EXPECT_EQ(read_text(dir + "/v.mp4"), "whole");
    EXPECT_EQ(entries(dir), 1);
    std::remove((dir + "/v.mp4").c_str());
    ::rmdir(dir.c_str());
}
