#pragma once
// Files opened with O_CLOEXEC, which std::fstream and OpenCV's imread/imwrite cannot ask for: a
// child process (none today; a future helper, a shell-out in a tool) never inherits them.
// InFile and OutFile are a std::istream and a std::ostream over such a descriptor (libstdc++'s
// stdio_filebuf, which owns and closes it); readFile and writeFile move a whole file.
// Threading: like the std streams, one thread per object.
#include <ext/stdio_filebuf.h>

#include <ios>
#include <istream>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>

namespace lz {

/// A file read through an O_CLOEXEC descriptor. Not open (and failbit set) when it cannot be
/// opened; errno then says why.
class InFile : public std::istream {
 public:
  InFile();
  explicit InFile(const std::string& path, std::ios::openmode mode = std::ios::in);
  /// Opens path (closing what was open); false, with failbit, when it cannot.
  bool open(const std::string& path, std::ios::openmode mode = std::ios::in);
  bool is_open() const { return buf_ && buf_->is_open(); }
  void close();

 private:
  std::unique_ptr<__gnu_cxx::stdio_filebuf<char>> buf_;
};

/// A file written through an O_CLOEXEC descriptor (mode 0644): truncated, or appended to with
/// std::ios::app. Not open (and failbit set) when it cannot be opened; errno then says why.
class OutFile : public std::ostream {
 public:
  OutFile();
  explicit OutFile(const std::string& path, std::ios::openmode mode = std::ios::out | std::ios::trunc);
  /// Opens path (closing what was open); false, with failbit, when it cannot.
  bool open(const std::string& path, std::ios::openmode mode = std::ios::out | std::ios::trunc);
  bool is_open() const { return buf_ && buf_->is_open(); }
  /// Flushes and closes; failbit when either fails (a full disk shows here).
  void close();

 private:
  std::unique_ptr<__gnu_cxx::stdio_filebuf<char>> buf_;
};

/// The whole file into bytes; false (errno set) when it cannot be opened or read.
bool readFile(const std::string& path, std::string& bytes);
/// bytes as the whole file (created or truncated, mode 0644); false (errno set) on any failure.
bool writeFile(const std::string& path, std::string_view bytes);

}  // namespace lz
