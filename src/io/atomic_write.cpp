// Writing a file atomically: a temporary file in the target's folder, then rename. A failing write
// leaves the old file as it was and no temporary behind; errors give the operating system's reason.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <random>

#include "vtmotion/bvh.hpp"
#include "vtmotion/error.hpp"

namespace vtmotion {
namespace {

namespace fs = std::filesystem;

std::string reason(int error_number) { return std::strerror(error_number); }

// Writes all of `content` to `fd`; returns 0 or the errno of the failure.
int write_all(int fd, std::string_view content) {
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return 0;
}

}  // namespace

void write_text_file_atomic(const std::filesystem::path& path, std::string_view content) {
  const std::string shown = path.string();
  auto fail = [&](const std::string& why) { throw Error("cannot write '" + shown + "': " + why); };
  if (path.empty()) fail("empty file name");
  // A symbolic link is written through: the file it points to is replaced and the link stays a link.
  fs::path target = path;
  for (int hops = 0;; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(target, ec))) break;
    if (hops == 40) fail("too many levels of symbolic links");
    const fs::path next = fs::read_symlink(target, ec);
    if (ec) fail(ec.message());
    target = next.is_absolute() ? next : target.parent_path() / next;
  }
  struct stat old {};
  const bool exists = ::stat(target.c_str(), &old) == 0;
  if (exists && S_ISDIR(old.st_mode)) fail("it is a folder");
  if (exists && !S_ISREG(old.st_mode)) {
    // A device or a pipe (/dev/stdout, a FIFO): write into it; renaming over it would replace it.
    const int fd = ::open(target.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) fail(reason(errno));
    const int e = write_all(fd, content);
    if (::close(fd) != 0 && e == 0) fail(reason(errno));
    if (e != 0) fail(reason(e));
    return;
  }
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  {
    struct stat d {};
    if (::stat(dir.c_str(), &d) != 0) {
      const int e = errno;
      fail(e == ENOENT ? "the folder '" + dir.string() + "' does not exist" : "folder '" + dir.string() + "': " + reason(e));
    }
    if (!S_ISDIR(d.st_mode)) fail("'" + dir.string() + "' is not a folder");
  }
  std::random_device rd;
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp" + std::to_string(rd()));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) fail("cannot create a file in '" + dir.string() + "': " + reason(errno));
  int e = write_all(fd, content);
  // Overwriting keeps the file's permissions (and its owner where allowed), not the umask's.
  if (e == 0 && exists && ::fchmod(fd, old.st_mode & 07777) != 0) e = errno;
  if (e == 0 && exists && (old.st_uid != ::geteuid() || old.st_gid != ::getegid())) {
    [[maybe_unused]] const int ignored = ::fchown(fd, old.st_uid, old.st_gid);
  }
  if (::close(fd) != 0 && e == 0) e = errno;
  if (e == 0 && ::rename(tmp.c_str(), target.c_str()) != 0) e = errno;
  if (e != 0) {
    ::unlink(tmp.c_str());  // after taking errno: the reason is the write's, not the clean-up's
    fail(e == ENOSPC ? reason(e) + " (disk full)" : reason(e));
  }
}

}  // namespace vtmotion
