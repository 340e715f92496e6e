#include "base/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

namespace lookat::base {

void refuse_to_overwrite(const std::filesystem::path& path, bool force, std::string_view remedy) {
  if (!force && std::filesystem::exists(path)) {
    throw std::runtime_error(path.string() + " already exists; pass --force to " + std::string(remedy));
  }
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content, bool force) {
  namespace fs = std::filesystem;
  refuse_to_overwrite(path, force);
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(folder)) {
    throw std::runtime_error("cannot write " + path.string() + ": " + folder.string() +
                             (fs::exists(folder) ? " is not a folder" : " does not exist"));
  }
  const fs::path temporary = folder / ("." + path.filename().string() + ".tmp" + std::to_string(::getpid()));
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (!file) {
    throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
  }
  const bool written = std::fwrite(content.data(), 1, content.size(), file) == content.size();
  const int write_errno = errno;
  const bool flushed = std::fflush(file) == 0 && ::fsync(::fileno(file)) == 0;
  const int flush_errno = errno;
  std::fclose(file);
  if (!written || !flushed) {
    fs::remove(temporary);
    throw std::runtime_error("cannot write " + path.string() + ": " +
                             std::strerror(!written ? write_errno : flush_errno) + "; nothing was changed");
  }
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) {
    fs::remove(temporary);
    throw std::runtime_error("cannot write " + path.string() + ": " + ec.message());
  }
}

}  // namespace lookat::base
