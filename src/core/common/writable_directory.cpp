#include "rcbc/common/writable_directory.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;

namespace rcbc {

namespace {

std::string probe(const std::string& dir) {
  const std::string file = (fs::path(dir) / (".rcbc_write_probe_" + std::to_string(::getpid()))).string();
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return std::string("cannot create a file in it: ") + std::strerror(errno);
  const bool written = ::write(fd, "x", 1) == 1;
  const int write_errno = errno;
  ::close(fd);
  const bool removed = ::unlink(file.c_str()) == 0;
  const int unlink_errno = errno;
  if (!written) return std::string("cannot write a file in it: ") + std::strerror(write_errno);
  if (!removed) return std::string("cannot remove a file from it: ") + std::strerror(unlink_errno);
  return "";
}

}  // namespace

std::string directoryUnwritableReason(const std::string& dir) {
  std::error_code ec;
  if (fs::is_directory(dir, ec)) return probe(dir);
  // Missing: create it (and its missing parents) for the probe, then remove what was created,
  // so a check that is followed by a refusal leaves nothing behind.
  std::vector<fs::path> created;
  for (fs::path p = fs::absolute(dir, ec); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    created.push_back(p);
    if (p == p.parent_path()) break;
  }
  fs::create_directories(dir, ec);
  std::string why;
  if (ec)
    why = "cannot create it: " + ec.message();
  else if (!fs::is_directory(dir, ec))
    why = "cannot create it: Not a directory";
  else
    why = probe(dir);
  for (const auto& p : created) fs::remove(p, ec);  // deepest first; only empty ones go
  return why;
}

}  // namespace rcbc
