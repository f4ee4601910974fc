// Output files written whole or not at all (docs/architecture.md, "Output files").
//
// Every file a command writes goes through write_output_file: the bytes go to a temporary file beside
// the target, every write, the fsync and the close are checked, and the temporary file is renamed
// over the target. On any failure the temporary file is removed, the target is left as it was, and
// an OutputError names the path and the system's reason (strerror): the command exits 1.
//
// Testing seam: with BEAMRIDE_FAIL_OUTPUT_AT=N in the environment, the Nth output operation of the
// process (each write, fsync, close and rename counted together, from 1) fails with ENOSPC, as on a
// full disk. Unset, nothing is counted.
#pragma once

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace beamride::studies {

// A write, sync, close or rename of an output failed: exit 1.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes `content` to `path` atomically (above). Throws OutputError.
void write_output_file(const std::filesystem::path& path, std::string_view content);

// Writes all of `data` to the open descriptor `fd`, retrying short and interrupted writes; an
// OutputError naming `path` and errno's reason when one fails (e.g. ENOSPC on /dev/full).
void write_all(int fd, std::string_view data, const std::string& path);

// An output built in memory through a stream and written by commit(); nothing is written when it
// is destroyed without commit() (a failed command leaves no partial file).
class OutputFile {
 public:
  explicit OutputFile(std::filesystem::path path) : path_(std::move(path)) {}
  std::ostream& stream() { return text_; }
  const std::filesystem::path& path() const { return path_; }
  void commit() { write_output_file(path_, text_.view()); }

 private:
  std::filesystem::path path_;
  std::ostringstream text_;
};

// True when both paths exist and are the same file (device and inode), whatever their spelling.
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

// An output directory (the value of `flag`, created by the command if missing) must be a directory
// the process can write, or be creatable in one: InputError otherwise, before any work is done.
void require_writable_directory(const std::string& dir, const std::string& flag);

// A command's input, named by its flag or position ("--db", "A", "IN 2") and its path.
struct NamedPath {
  std::string flag, path;
};

// InputError (exit 2) naming both when `output` is the same file as one of `inputs`: a command
// never overwrites what it reads.
void refuse_output_over_input(const NamedPath& output, const std::vector<NamedPath>& inputs);

}  // namespace beamride::studies
