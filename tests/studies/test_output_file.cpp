// studies/files/output_file: outputs written whole or not at all, checked on a device that is always
// full (/dev/full: every write fails with ENOSPC), and the same-file test the commands share.
#include "studies/files/output_file.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "studies/files/input_error.hpp"
#include "tests/support/cli_helpers.hpp"

using beamride::testing::read_file;
using beamride::testing::TempDir;
using beamride::testing::write_file;
namespace fs = std::filesystem;
namespace studies = beamride::studies;

namespace {
std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}
}  // namespace

// The stream path on a full device: the write fails, and the error names the path and strerror's
// reason (a plain std::ofstream reports nothing until it is checked, and then no reason).
TEST(OutputFile, WriteToDevFullFailsWithTheSystemsReason) {
  const int fd = ::open("/dev/full", O_WRONLY | O_CLOEXEC);
  if (fd < 0) GTEST_SKIP() << "no /dev/full on this machine";
  try {
    studies::write_all(fd, std::string(100000, 'x'), "/dev/full");
    ADD_FAILURE() << "a write to /dev/full succeeded";
  } catch (const studies::OutputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/dev/full"), std::string::npos) << what;
    EXPECT_NE(what.find("No space left on device"), std::string::npos) << what;
  }
  ::close(fd);
}

// A file is replaced whole, and no temporary file is left beside it.
TEST(OutputFile, ReplacesTheTargetAndLeavesNothingElse) {
  TempDir t;
  write_file(t.path / "a.txt", "old");
  studies::write_output_file(t.path / "a.txt", "new contents\n");
  EXPECT_EQ(read_file(t.path / "a.txt"), "new contents\n");
  studies::OutputFile f(t.path / "b.csv");
  f.stream() << "x,y\n1,2\n";
  EXPECT_FALSE(fs::exists(t.path / "b.csv")) << "nothing is written before commit()";
  f.commit();
  EXPECT_EQ(read_file(t.path / "b.csv"), "x,y\n1,2\n");
  EXPECT_EQ(entries(t.path), 2u);
}

// A directory that cannot hold the temporary file: an OutputError naming it, the target untouched.
TEST(OutputFile, AMissingDirectoryIsAnErrorNamingThePath) {
  TempDir t;
  try {
    studies::write_output_file(t.path / "no" / "x.json", "{}");
    ADD_FAILURE() << "wrote into a missing directory";
  } catch (const studies::OutputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((t.path / "no" / "x.json").string()), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
  EXPECT_EQ(entries(t.path), 0u);
}

// Same file by device and inode, whatever the spelling: a hard link and a "./" path are the input.
TEST(OutputFile, SameFileSeesThroughSpellingsAndLinks) {
  TempDir t;
  write_file(t.path / "in.db", "x");
  fs::create_hard_link(t.path / "in.db", t.path / "link.db");
  EXPECT_TRUE(studies::same_file(t.path / "in.db", t.path / "." / "in.db"));
  EXPECT_TRUE(studies::same_file(t.path / "in.db", t.path / "link.db"));
  EXPECT_FALSE(studies::same_file(t.path / "in.db", t.path / "other.db"));
  try {
    studies::refuse_output_over_input({"-o", (t.path / "link.db").string()},
                                      {{"--db", (t.path / "in.db").string()}});
    ADD_FAILURE() << "an output over the input was accepted";
  } catch (const studies::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("-o"), std::string::npos) << what;
    EXPECT_NE(what.find("--db"), std::string::npos) << what;
    EXPECT_NE(what.find("link.db"), std::string::npos) << what;
    EXPECT_NE(what.find("in.db"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(studies::refuse_output_over_input({"-o", (t.path / "new.db").string()},
                                                    {{"--db", (t.path / "in.db").string()}}));
}
