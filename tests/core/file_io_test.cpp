// lz::InFile, lz::OutFile, readFile and writeFile: the same bytes as the std streams, descriptors
// with O_CLOEXEC (read back from /proc/self/fdinfo), and failures that show.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "lz/core/file_io.hpp"

namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("lz_file_io_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

// The flags (octal, as /proc prints them) of this process's descriptor open on path; -1 if none is.
long openFlagsOf(const fs::path& path) {
  for (const auto& e : fs::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    if (fs::read_symlink(e.path(), ec) != fs::absolute(path)) continue;
    std::ifstream info("/proc/self/fdinfo/" + e.path().filename().string());
    std::string key;
    while (info >> key) {
      if (key == "flags:") {
        std::string octal;
        info >> octal;
        return std::stol(octal, nullptr, 8);
      }
    }
  }
  return -1;
}

constexpr long kCloexec = 02000000;  // O_CLOEXEC as /proc/<pid>/fdinfo shows it

}  // namespace

TEST(FileIo, StreamsWriteAndReadTheSameBytesOnCloexecDescriptors) {
  const fs::path p = scratch("a.txt");
  {
    lz::OutFile out(p.string());
    ASSERT_TRUE(out.is_open());
    const long flags = openFlagsOf(p);
    ASSERT_GE(flags, 0) << "no descriptor open on " << p;
    EXPECT_NE(flags & kCloexec, 0) << std::oct << flags;
    out << "line 1\n" << 42 << ' ' << 2.5 << '\n';
    out.close();
    EXPECT_TRUE(out.good());
    EXPECT_FALSE(out.is_open());
    EXPECT_EQ(openFlagsOf(p), -1) << "closed";
  }
  {
    lz::OutFile app(p.string(), std::ios::app);
    app << "line 3\n";
  }
  lz::InFile in(p.string());
  ASSERT_TRUE(in.is_open());
  EXPECT_NE(openFlagsOf(p) & kCloexec, 0);
  std::string first;
  std::getline(in, first);
  int n = 0;
  double x = 0;
  in >> n >> x;
  EXPECT_EQ(first, "line 1");
  EXPECT_EQ(n, 42);
  EXPECT_DOUBLE_EQ(x, 2.5);
  std::stringstream rest;
  rest << in.rdbuf();
  EXPECT_EQ(rest.str(), "\nline 3\n");

  std::string whole;
  ASSERT_TRUE(lz::readFile(p.string(), whole));
  EXPECT_EQ(whole, "line 1\n42 2.5\nline 3\n");
  ASSERT_TRUE(lz::writeFile(p.string(), "new"));
  ASSERT_TRUE(lz::readFile(p.string(), whole));
  EXPECT_EQ(whole, "new");
  fs::remove_all(p.parent_path());
}

TEST(FileIo, FailuresShow) {
  lz::InFile missing("/nonexistent/lz/file");
  EXPECT_FALSE(missing.is_open());
  EXPECT_TRUE(missing.fail());
  std::string line;
  EXPECT_FALSE(static_cast<bool>(std::getline(missing, line)));
  lz::OutFile nowhere("/nonexistent/lz/file");
  EXPECT_FALSE(nowhere.is_open());
  EXPECT_TRUE(nowhere.fail());
  std::string bytes;
  errno = 0;
  EXPECT_FALSE(lz::readFile("/nonexistent/lz/file", bytes));
  EXPECT_EQ(errno, ENOENT);
  // A full disk: the bytes cannot all go, and close says so.
  lz::OutFile full("/dev/full");
  ASSERT_TRUE(full.is_open());
  full << std::string(1 << 20, 'x');
  full.close();
  EXPECT_TRUE(full.fail());
  errno = 0;
  EXPECT_FALSE(lz::writeFile("/dev/full", "x"));
  EXPECT_EQ(errno, ENOSPC);
}
