// SPDX-License-Identifier: BSD-3-Clause
#include "physics/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "physics/errors.h"

namespace phd::physics {
namespace {

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a plain file";
}

std::string size_text(std::uintmax_t bytes) {
  if (bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  if (bytes >= kMiB) return std::to_string(bytes / kMiB) + "." + std::to_string(bytes % kMiB * 10 / kMiB) + " MiB";
  return std::to_string(bytes) + " bytes";
}

void check_stat(const std::string& path, const struct stat& st, std::uintmax_t max_bytes, const std::string& what) {
  if (!S_ISREG(st.st_mode)) {
    throw InputError(path + ": " + what + " is not a regular file (it is " + kind_of(st.st_mode) + ")");
  }
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) {
    throw InputError(path + ": " + what + " is " + size_text(static_cast<std::uintmax_t>(st.st_size)) +
                     ", more than the " + size_text(max_bytes) + " accepted");
  }
}

}  // namespace

void check_regular_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw InputError(path + ": cannot open " + what + " (" + std::strerror(errno) + ")");
  }
  check_stat(path, st, max_bytes, what);
}

std::string read_regular_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what) {
  check_regular_file(path, max_bytes, what);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw InputError(path + ": cannot open " + what + " (" + std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    throw InputError(path + ": cannot read " + what + " (" + std::strerror(errno) + ")");
  }
  try {
    check_stat(path, st, max_bytes, what);
  } catch (...) {
    ::close(fd);
    throw;
  }
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw InputError(path + ": cannot read " + what + " (" + std::strerror(err) + ")");
    }
    if (n == 0) break;
    text.append(buf, static_cast<size_t>(n));
    if (text.size() > max_bytes) {  // grew while being read
      ::close(fd);
      throw InputError(path + ": " + what + " is more than the " + size_text(max_bytes) + " accepted");
    }
  }
  ::close(fd);
  return text;
}

}  // namespace phd::physics
