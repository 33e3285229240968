#include "core/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/error.h"

namespace gtrs::core {

std::string ReadFileBytes(const std::string& path) {
  // A folder opens as a stream on Linux and reads as empty.
  Require(!std::filesystem::is_directory(path), path, "cannot read the file: it is a folder");
  std::ifstream in(path, std::ios::binary);
  Require(static_cast<bool>(in), path, "cannot read the file");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Require(!in.bad(), path, "cannot read the file");
  return bytes;
}

void CreateFolders(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw InputError(path, "cannot create the folder: " + ec.message());
}

namespace {

// Writes all of `bytes` to `fd`; false (errno set) on failure.
bool WriteAll(int fd, std::string_view bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

void WriteFileAtomic(const std::string& path, std::string_view bytes, Durability durability) {
  // A device or pipe (/dev/stdout, /dev/null, a FIFO) is written in place:
  // renaming a file over it would replace the device.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status) &&
      !std::filesystem::is_directory(status)) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0)
      throw InputError(path, std::string("cannot open for writing: ") + std::strerror(errno));
    const bool wrote = WriteAll(fd, bytes);
    const int err = errno;
    ::close(fd);
    if (!wrote) throw InputError(path, std::string("cannot write: ") + std::strerror(err));
    return;
  }
  const std::string tmp = path + ".tmp";
  // Every failure removes the temporary file and says what the system said
  // (a full disk, a size limit, a read-only or missing folder), so nothing
  // half-written is left that a later run could take for a result.
  const auto fail = [&](const char* what, int err) {
    ::unlink(tmp.c_str());
    throw InputError(path, std::string(what) + ": " + std::strerror(err));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw InputError(path, std::string("cannot create the file: ") + std::strerror(errno));
  if (!WriteAll(fd, bytes)) {
    const int err = errno;
    ::close(fd);
    fail("cannot write the file", err);
  }
  if (durability == Durability::kSynced && ::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    fail("cannot write the file to disk", err);
  }
  if (::close(fd) != 0) fail("cannot write the file", errno);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot put the file in place", errno);
}

std::string PathBeside(const std::string& file, const std::string& p) {
  if (std::filesystem::path(p).is_absolute()) return p;
  return (std::filesystem::path(file).parent_path() / p).lexically_normal().string();
}

}  // namespace gtrs::core
