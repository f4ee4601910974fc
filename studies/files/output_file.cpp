#include "studies/files/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "studies/files/input_error.hpp"

namespace beamride::studies {

namespace fs = std::filesystem;

namespace {

// The testing seam: which operation fails (0: none), read once from the environment.
long fail_at() {
  static const long n = [] {
    const char* v = std::getenv("BEAMRIDE_FAIL_OUTPUT_AT");
    return v ? std::strtol(v, nullptr, 10) : 0L;
  }();
  return n;
}

// Counts one output operation; true when the seam makes this one fail (errno is then ENOSPC).
bool injected_failure() {
  static std::atomic<long> count{0};
  if (fail_at() <= 0) return false;
  if (++count != fail_at()) return false;
  errno = ENOSPC;
  return true;
}

[[noreturn]] void fail(const std::string& what, const std::string& path, int error) {
  throw OutputError("cannot " + what + " " + path + ": " + std::strerror(error));
}

}  // namespace

void write_all(int fd, std::string_view data, const std::string& path) {
  while (!data.empty()) {
    const std::size_t chunk = std::min<std::size_t>(data.size(), std::size_t{1} << 20);
    const ssize_t n = injected_failure() ? -1 : ::write(fd, data.data(), chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write", path, n < 0 ? errno : EIO);
    data.remove_prefix(static_cast<std::size_t>(n));
  }
}

void write_output_file(const fs::path& path, std::string_view content) {
  static std::atomic<unsigned> serial{0};
  const std::string target = path.string();
  const std::string tmp = target + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(serial++);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  // Every message names the target (the temporary file is gone by then) and the step that failed.
  if (fd < 0) fail("write", target + " (creating " + tmp + ")", errno);
  const auto discard = [&](int error, const std::string& step) {
    ::unlink(tmp.c_str());
    fail("write", target + " (" + step + ")", error);
  };
  try {
    write_all(fd, content, target);
  } catch (const OutputError&) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (injected_failure() || ::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    discard(error, "fsync");
  }
  // close() can report a deferred write error (NFS, quotas): checked like a write.
  if (injected_failure()) {
    const int error = errno;
    ::close(fd);
    discard(error, "close");
  }
  if (::close(fd) != 0) discard(errno, "close");
  if (injected_failure() || ::rename(tmp.c_str(), target.c_str()) != 0) discard(errno, "rename from " + tmp);
  // The rename itself reaches the disk with the directory; a directory that cannot be synced
  // (some file systems refuse) leaves the file whole all the same.
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

bool same_file(const fs::path& a, const fs::path& b) {
  struct stat sa {
  }, sb{};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void require_writable_directory(const std::string& dir, const std::string& flag) {
  const auto bad = [&](const std::string& found) {
    return InputError("command line", InputIssue{flag, "a directory this process can write", found});
  };
  if (dir.empty()) throw bad("an empty name");
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec);
  if (ec) throw bad("'" + dir + "' (" + ec.message() + ")");
  // The deepest part that exists is where the files or the missing directories will be created.
  while (!fs::exists(p, ec) && p.has_relative_path()) p = p.parent_path();
  if (!fs::is_directory(p, ec))
    throw bad("'" + dir + "', where " + p.string() + " is " + (fs::exists(p, ec) ? "a file" : "missing"));
  if (::access(p.c_str(), W_OK | X_OK) != 0)
    throw bad("'" + dir + "', where " + p.string() + " is not writable: " + std::strerror(errno));
}

void refuse_output_over_input(const NamedPath& output, const std::vector<NamedPath>& inputs) {
  for (const NamedPath& in : inputs)
    if (same_file(output.path, in.path))
      throw InputError(
          "command line",
          InputIssue{output.flag, "a file that is not one of the command's inputs",
                     "'" + output.path + "', which is the " + in.flag + " input '" + in.path + "'"});
}

}  // namespace beamride::studies
