// POSIX whole-file read and write with clear errors.
#include "base/file_bytes.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace hdrcast {

Result<void> read_file_bytes(const std::string& path, FrameBytes& out, size_t max_bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return Error{ErrorCode::io, fmt::format("{}: cannot open: {}", path, std::strerror(errno))};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const int err = errno;
    ::close(fd);
    return Error{ErrorCode::io, fmt::format("{}: not a regular file{}", path,
                                            err ? std::string(": ") + std::strerror(err) : "")};
  }
  if (uint64_t(st.st_size) > max_bytes) {
    ::close(fd);
    return Error{ErrorCode::limit, fmt::format("{}: {} bytes is more than the limit of {} bytes",
                                               path, uint64_t(st.st_size), max_bytes)};
  }
  out.resize(size_t(st.st_size));
  size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = ::read(fd, out.data() + done, out.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      out.resize(done);
      if (n == 0) break;  // the file shrank while we read it: decode what is there
      return Error{ErrorCode::io,
                   fmt::format("{}: read failed at byte {}: {}", path, done, std::strerror(err))};
    }
    done += size_t(n);
  }
  ::close(fd);
  return {};
}

Result<void> write_file_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    return Error{ErrorCode::io, fmt::format("{}: cannot create: {}", tmp, std::strerror(errno))};
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      return Error{ErrorCode::io, fmt::format("{}: write failed: {}", tmp, std::strerror(err))};
    }
    done += size_t(n);
  }
  if (::close(fd) != 0 || ::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    return Error{ErrorCode::io, fmt::format("{}: cannot write: {}", path, std::strerror(err))};
  }
  return {};
}

}  // namespace hdrcast
