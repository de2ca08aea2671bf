#include "colonsim/common/fs.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "colonsim/common/error.h"

namespace colonsim {
namespace {

std::string Hint(int err) {
  switch (err) {
    case ENOENT:
    case ENOTDIR: return "check the path; the folder must exist";
    case EACCES:
    case EPERM:
    case EROFS: return "the folder must be writable: choose another place or fix its permissions";
    case ENOSPC:
    case EDQUOT:
    case EFBIG: return "free some disk space (or raise the quota) and run again";
    case EISDIR: return "the path is a folder: name a file";
    default: return "check the path, the folder's permissions and the free disk space";
  }
}

// a name no other writer (thread or process) of the same file uses
std::string TempName(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

[[noreturn]] void WriteFailed(const std::string& path, int err) {
  throw Error("cannot write " + path + ": " + OsReason(err));
}

// all of `bytes` to `fd`, then to the disk; the errno of the failure, or 0
int WriteAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return ::fsync(fd) == 0 ? 0 : errno;
}

}  // namespace

std::string OsReason(int err) { return std::string(std::strerror(err)) + "; hint: " + Hint(err); }

void WriteFileAtomic(const std::string& path, std::string_view bytes) {
  const std::string tmp = TempName(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) WriteFailed(path, errno);
  int err = WriteAll(fd, bytes);
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err == 0 && std::rename(tmp.c_str(), path.c_str()) != 0) err = errno;
  if (err != 0) {
    std::remove(tmp.c_str());
    WriteFailed(path, err);
  }
}

std::string ReadFile(const std::string& path, std::string_view what) {
  auto fail = [&](int err) {
    return Error("cannot read " + std::string(what) + " " + path + ": " + std::strerror(err) +
                 "; hint: check the path and that the file is readable");
  };
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw fail(errno);
  std::string text;
  char buf[1 << 16];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  const int err = std::ferror(f) ? errno : 0;
  std::fclose(f);
  if (err != 0) throw fail(err);
  return text;
}

}  // namespace colonsim
