// SPDX-License-Identifier: BSD-3-Clause
#include "physics/output_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "physics/errors.h"

namespace fs = std::filesystem;

namespace phd {
namespace {

constexpr size_t kNameMax = 255;  // bytes in one path component (NAME_MAX on Linux file systems)

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  return "not a regular file";
}

// Throws when target exists and is not a regular file.
void refuse_non_regular(const std::string& target, const std::string& what) {
  struct stat st{};
  if (::lstat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    throw InputError(what + " " + target + ": exists and is " + kind_of(st.st_mode) +
                     ", not a regular file; PHD Lab writes only regular files: choose another path");
  }
}

}  // namespace

bool name_fits(const std::string& name, size_t suffix_len) { return name.size() + suffix_len <= kNameMax; }

std::string hex_hash(std::string_view text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string partial_path(const std::string& target) {
  static std::atomic<unsigned> counter{0};
  const std::string suffix = ".partial-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const fs::path p(target);
  const std::string name = p.filename().string();
  if (name_fits(name, suffix.size())) return target + suffix;
  return (p.parent_path() / (".phdlab-" + hex_hash(name) + suffix)).string();
}

void check_output_target(const std::string& target, const std::string& what) {
  if (target.empty()) throw InputError(what + ": expected a file path, got an empty string");
  refuse_non_regular(target, what);
  const fs::path p(target);
  if (p.filename().empty() || p.filename() == "." || p.filename() == "..") {
    throw InputError(what + " " + target + ": expected a file path, not a folder");
  }
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec) || ::access(dir.c_str(), W_OK) != 0) {
    throw InputError(what + " " + target + ": cannot write there: folder " + dir.string() +
                     " does not exist or is not writable");
  }
}

void commit_partial(const std::string& partial, const std::string& target, const std::string& what) {
  try {
    refuse_non_regular(target, what);
  } catch (...) {
    std::remove(partial.c_str());
    throw;
  }
  if (std::rename(partial.c_str(), target.c_str()) != 0) {
    const int err = errno;
    std::remove(partial.c_str());
    throw InputError(what + " " + target + ": cannot write file: " + std::strerror(err));
  }
}

void write_file_atomically(const std::string& target, std::string_view content, const std::string& what) {
  const std::string tmp = partial_path(target);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw InputError(what + " " + target + ": cannot write file: " + std::strerror(errno));
  errno = 0;
  bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const int write_err = errno;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    throw InputError(what + " " + target + ": cannot write file (" + std::strerror(write_err ? write_err : EIO) +
                     "; disk full?)");
  }
  commit_partial(tmp, target, what);
}

}  // namespace phd
