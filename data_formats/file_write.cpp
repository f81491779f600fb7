#include "data_formats/file_write.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace mpapic {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& file, const std::string& what, int err) {
  throw WriteError(file.string() + ": " + what + (err ? std::string(": ") + std::strerror(err) : std::string()));
}

// fsync reports what delayed allocation left for later (ENOSPC on ext4); close too (NFS).
void sync_file(const fs::path& tmp, const fs::path& file) {
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(file, "cannot reopen the file just written", errno);
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    fail(file, "write failed", err);
  }
  if (::close(fd) != 0) fail(file, "write failed", errno);
}

}  // namespace

fs::path temporary_name(const fs::path& file) {
  return file.parent_path() / ("." + file.filename().string() + ".tmp");
}

void write_through_temporary(const fs::path& file, const std::function<void(const fs::path&)>& write) {
  const fs::path tmp = temporary_name(file);
  std::error_code ec;
  try {
    write(tmp);
    if (!fs::is_regular_file(tmp, ec)) fail(file, "write failed (nothing was written)", 0);
    sync_file(tmp, file);
  } catch (const WriteError&) {
    fs::remove(tmp, ec);
    throw;
  } catch (const std::exception& e) {
    fs::remove(tmp, ec);
    throw WriteError(std::string(e.what()).starts_with(file.string()) ? e.what() : file.string() + ": " + e.what());
  }
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    fail(file, "cannot rename the temporary " + tmp.filename().string() + " into place", ec.value());
  }
}

void write_text_file(const fs::path& file, const std::string& text) {
  write_through_temporary(file, [&](const fs::path& tmp) {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail(file, "cannot write", errno);
    const char* p = text.data();
    std::size_t left = text.size();
    while (left > 0) {
      const ssize_t n = ::write(fd, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const int err = n < 0 ? errno : EIO;
        ::close(fd);
        fail(file, "write failed", err);
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    if (::close(fd) != 0) fail(file, "write failed", errno);
  });
}

void require_writable_directory(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw PathError(dir.string() + ": the " + what + " is a file; expected a directory");
  fs::create_directories(dir, ec);
  if (ec) throw PathError(dir.string() + ": cannot create the " + what + ": " + ec.message());
  // Try it: access() says yes to root on a directory without write permission bits.
  const fs::path probe = dir / ".mpapic_write_probe";
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw PathError(dir.string() + ": cannot write in the " + what + ": " + std::strerror(errno));
  ::close(fd);
  fs::remove(probe, ec);
}

}  // namespace mpapic
