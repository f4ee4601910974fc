// Hostile input at the parsers: files that are not regular files, nesting, duplicate
// keys, long names, out-of-range integers, oversized studies and maps, file caches, and thread
// creation that fails. Each case ends in a clean InputError naming the place, never a crash.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "core/impulse/datamap.hpp"
#include "studies/files/impulse_map_file.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/input_file.hpp"
#include "studies/files/memory.hpp"
#include "studies/files/study.hpp"
#include "studies/files/validator.hpp"
#include "studies/files/vehicle_file.hpp"
#include "studies/run/executor.hpp"

using namespace beamride::studies;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  TempDir() {
    path = fs::temp_directory_path() /
           ("beamride-limits-" + std::to_string(::getpid()) + "-" + std::to_string(n++));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path path;
  static inline int n = 0;
};

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// The single issue of an InputError thrown by f, or fails.
template <class F>
InputIssue issue_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    EXPECT_FALSE(e.issues().empty());
    return e.issues().empty() ? InputIssue{} : e.issues().front();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

Study parse(const std::string& text, StudyLimits limits = {}) {
  return parse_study(parse_json_text(text, "t.json"), "t.json", "h", limits);
}

std::string nested(int depth) {
  return std::string(depth, '[') + std::string(depth, ']');
}

}  // namespace

// /dev/zero would be read until memory runs out and a FIFO would block for ever: both are refused
// from what the open file is, before a byte is read. So are directories and names too long.
TEST(InputFile, OnlyRegularFilesAreRead) {
  TempDir t;
  EXPECT_NE(issue_of([] { read_input_file("/dev/zero"); }).found.find("character device"), std::string::npos);
  const fs::path fifo = t.path / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(issue_of([&] { read_input_file(fifo.string()); }).found.find("FIFO"), std::string::npos);
  EXPECT_NE(issue_of([&] { read_input_file(t.path.string()); }).found.find("directory"), std::string::npos);
  EXPECT_NE(issue_of([&] { read_input_file(std::string(5000, 'a')); }).found.find("too long"),
            std::string::npos);
  EXPECT_NE(issue_of([&] { read_input_file((t.path / "missing").string()); }).found.find("no such file"),
            std::string::npos);
  EXPECT_FALSE(path_exists(std::string(5000, 'a')));  // std::filesystem::exists throws here
  write(t.path / "ok.json", "{\"a\": 1}");
  EXPECT_EQ(load_json_file((t.path / "ok.json").string()), json({{"a", 1}}));
}

TEST(InputFile, TooLargeFileIsRefusedBeforeReading) {
  TempDir t;
  const fs::path big = t.path / "big.json";
  { std::ofstream(big) << "x"; }
  fs::resize_file(big, kMaxInputFileBytes + 1);  // sparse: no disk used
  const InputIssue i = issue_of([&] { read_input_file(big.string()); });
  EXPECT_NE(i.found.find("the limit is 256 MiB"), std::string::npos) << i.found;
}

// A description of 100,000 nested arrays overflowed the stack of every recursive consumer.
TEST(JsonText, NestingDeeperThanTheLimitIsRefusedAtItsPath) {
  EXPECT_NO_THROW(parse_json_text(nested(kMaxJsonDepth), "t"));
  const InputIssue i = issue_of([] { parse_json_text("{\"d\": " + nested(100000) + "}", "t"); });
  EXPECT_EQ(i.path.rfind("/d/0/0", 0), 0u) << i.path;
  EXPECT_NE(i.expected.find("at most 64 levels"), std::string::npos);
  issue_of([] { parse_json_text(std::string(100000, '{'), "t"); });
}

TEST(JsonText, DuplicateKeysAreRefusedNamingTheKey) {
  InputIssue i = issue_of([] { parse_json_text(R"({"name": "a", "kind": "x", "name": "b"})", "t"); });
  EXPECT_EQ(i.path, "/name");
  EXPECT_NE(i.found.find("'name' twice"), std::string::npos);
  i = issue_of([] { parse_json_text(R"({"v": [1, {"x": 1, "y": {"a/b": 1, "a/b": 2}}]})", "t"); });
  EXPECT_EQ(i.path, "/v/1/y/a~1b");
  EXPECT_NO_THROW(parse_json_text(R"([{"a": 1}, {"a": 2}])", "t"));  // the same key in two objects is fine
}

TEST(JsonText, SyntaxErrorsAndNonFiniteLiterals) {
  const InputIssue i = issue_of([] { parse_json_text("{\n  \"a\": 1,\n  oops\n}", "t"); });
  EXPECT_NE(i.found.find("line 3"), std::string::npos) << i.found;
  const json marked = parse_json_text(R"({"a": NaN, "b": -Infinity, "c": 1e999, "d": [1, -inf]})", "t");
  const auto issues =
      validate(json::parse(R"({"additionalProperties": {"type": ["number", "array"]}})"), marked);
  // A literal that JSON does not allow is reported wherever it is, typed by the schema or not (/d/1).
  ASSERT_EQ(issues.size(), 4u);
  std::vector<std::string> paths;
  for (const auto& x : issues) paths.push_back(x.path);
  std::sort(paths.begin(), paths.end());
  EXPECT_EQ(paths, (std::vector<std::string>{"/a", "/b", "/c", "/d/1"}));
}

// std::regex recursed per character: a 200,000-character name overflowed the stack.
TEST(Validator, NamesAreCheckedWithoutRegularExpressionsAndAreLimitedInLength) {
  const std::string study = R"({"name": ")" + std::string(200000, 'a') +
                            R"(", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1})";
  const InputIssue i = issue_of([&] { parse(study); });
  EXPECT_EQ(i.path, "/name");
  EXPECT_NE(i.expected.find("at most 100 characters"), std::string::npos);
  EXPECT_EQ(issue_of([] {
              parse(R"({"name": "-x", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1})");
            }).path,
            "/name");
  EXPECT_NO_THROW(
      parse(R"({"name": "a.B_9-z", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1})"));
}

// Seeds >= 2^63 were stored negative and 2^64 was clamped: refused, exactly at the bound.
TEST(Validator, IntegersAreComparedExactlyAndFitTheirCppType) {
  const auto seeds = [](const std::string& s) {
    return R"({"name": "s", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1, "seeds": [)" + s +
           "]}";
  };
  EXPECT_EQ(parse(seeds("9223372036854775807")).runs.at(0).seed, 9223372036854775807ull);
  EXPECT_EQ(issue_of([&] { parse(seeds("9223372036854775808")); }).path, "/seeds/0");
  EXPECT_EQ(issue_of([&] { parse(seeds("18446744073709551616")); }).path, "/seeds/0");  // a float
  EXPECT_EQ(issue_of([&] { parse(seeds("-1")); }).path, "/seeds/0");
  // An integer field without an explicit maximum holds a 32-bit int (what the kinds read it into).
  const json schema = json::parse(R"({"type": "integer", "minimum": 1})");
  EXPECT_TRUE(validate(schema, json(2147483647)).empty());
  EXPECT_FALSE(validate(schema, json(2147483648ll)).empty());
  EXPECT_FALSE(validate(schema, json(1e300)).empty());  // integral, but no integer the file can mean
  EXPECT_TRUE(validate(schema, json(1e3)).empty());
}

// dimension 1e9 ended in bad_alloc: the schema bounds it.
TEST(Validator, OptimizerBenchmarkDimensionIsBounded) {
  const InputIssue i = issue_of([] {
    parse(R"({"name": "d", "kind": "optimizer_benchmark", "function": "sphere", "dimension": 1000000000,
              "optimizer": {"kind": "ga"}})");
  });
  EXPECT_EQ(i.path, "/dimension");
}

// A 10^7-run matrix headed for 17 GB: the size is checked from the lists' lengths, before expansion.
TEST(StudyLimits, RunCountAndMemoryEstimateAreCheckedBeforeExpansion) {
  const std::string twelve = R"({"name": "m", "kind": "scaling_theory", "vehicle": "type200",
    "matrix": {"mass_kg": [1, 2, 3, 4, 5, 6]}, "seeds": [1, 2]})";
  EXPECT_EQ(parse(twelve, {12}).runs.size(), 12u);
  const InputIssue i = issue_of([&] { parse(twelve, {11}); });
  EXPECT_NE(i.expected.find("at most 11 runs"), std::string::npos);
  EXPECT_NE(i.found.find("12 runs = 1 variant(s) x 6 (mass_kg) x 2 seed(s)"), std::string::npos) << i.found;
  // 10^4 x 10^4 runs of 10^3 parameters each: terabytes, whatever the limit on the count.
  json masses = json::array(), seeds = json::array(), start = json::array();
  for (int k = 0; k < 10000; ++k) masses.push_back(1 + k), seeds.push_back(k);
  for (int k = 0; k < 1000; ++k) start.push_back(0.5);
  const json huge = {{"name", "h"},
                     {"kind", "optimizer_benchmark"},
                     {"function", "sphere"},
                     {"dimension", 1000},
                     {"start", start},
                     {"optimizer", {{"kind", "ga"}}},
                     {"matrix", {{"target", masses}}},
                     {"seeds", seeds}};
  const InputIssue m = issue_of([&] { parse(huge.dump(), {std::size_t{1} << 40}); });
  EXPECT_NE(m.expected.find("half of this machine's memory"), std::string::npos) << m.expected;
  // Products that overflow 64 bits.
  json wide = {{"name", "w"}, {"kind", "scaling_theory"}, {"vehicle", "type200"}, {"matrix", json::object()}};
  json many = json::array();
  for (int k = 0; k < 100000; ++k) many.push_back(k + 1);
  for (const char* key : {"mass_kg", "length_exponent", "area_exponent", "inertia_exponent"})
    wide["matrix"][key] = many;
  EXPECT_NE(issue_of([&] { parse(wide.dump(), {SIZE_MAX}); }).found.find("more than 2^64"),
            std::string::npos);
}

// Every kind checks the files it names at validation: reference_area_scaling used to check its
// map's contents only at run time.
TEST(StudyFiles, EveryReferencedFileIsCheckedAtValidation) {
  const InputIssue i = issue_of([] {
    parse(R"({"name": "r", "kind": "reference_area_scaling", "vehicle": "type200", "map": "/etc/passwd",
              "mass_kg": 1, "design": {"area": {"lower": 0.5, "upper": 1.5}}})");
  });
  EXPECT_EQ(i.path, "/map");
  EXPECT_NE(i.expected.find("/etc/passwd"), std::string::npos);
  EXPECT_EQ(issue_of([] {
              parse(R"({"name": "v", "kind": "scaling_theory", "vehicle": "/dev/zero", "mass_kg": 1})");
            }).path,
            "/vehicle");
}

// A study of many runs names one vehicle many times: it is read once per file version.
TEST(FileCache, LoadsEachFileVersionOnce) {
  TempDir t;
  const fs::path p = t.path / "v.json";
  fs::copy_file(fs::path(BEAMRIDE_SOURCE_DIR) / "studies/vehicles/type200.json", p);
  const auto a = shared_vehicle(p.string()), b = shared_vehicle(p.string());
  EXPECT_EQ(a.get(), b.get());
  json d = json::parse(std::ifstream(p));
  d["mass_kg"] = 0.05;
  std::ofstream(p) << d.dump();
  const auto c = shared_vehicle(p.string());  // changed on disk (size differs): read again
  EXPECT_NE(c.get(), a.get());
  EXPECT_DOUBLE_EQ(c->vehicle.mass_kg, 0.05);
}

// Axes whose node count wraps around std::size_t passed the size check with empty values (0 == 0).
TEST(ImpulseMapFile, NodeCountIsCheckedBeforeTheValues) {
  json m =
      json::parse(std::ifstream(fs::path(BEAMRIDE_SOURCE_DIR) / "studies/vehicles/type200-linear.map.json"));
  const auto axis = [](std::size_t n) {
    json a = json::array();
    for (std::size_t k = 0; k < n; ++k) a.push_back(static_cast<double>(k));
    return a;
  };
  m["axes"] = {{"y_m", axis(2097152)}, {"z_m", axis(2097152)}, {"tilt_rad", axis(4194304)}};  // 2^64 nodes
  m["values"] = {{"dU_mps", json::array()}, {"dOmega_radps", json::array()}};
  const InputIssue i = issue_of([&] { map_from_json(m, "m.json"); });
  EXPECT_EQ(i.path, "/axes");
  EXPECT_NE(i.expected.find("at most 1000000 nodes"), std::string::npos);
}

TEST(Memory, ByteSizes) {
  EXPECT_EQ(parse_byte_size("4G"), std::uint64_t{4} << 30);
  EXPECT_EQ(parse_byte_size("512MiB"), std::uint64_t{512} << 20);
  EXPECT_EQ(parse_byte_size("1.5e9"), 1500000000u);
  EXPECT_EQ(parse_byte_size("100k"), 102400u);
  for (const char* bad : {"", "G", "4X", "-1G", "0", "4 G", "nan", "1e30"})
    EXPECT_FALSE(parse_byte_size(bad)) << bad;
  EXPECT_GT(memory_limit_bytes(), 0u);
}

// --jobs 5000 under a memory limit aborted (std::system_error escaping with threads running): the
// executor runs on the threads it could start.
// Hands out `n` tasks, one per call, from any thread.
std::function<std::optional<Task>()> tasks(std::vector<RunSpec>& specs, std::atomic<std::size_t>& next) {
  return [&specs, &next]() -> std::optional<Task> {
    const std::size_t i = next.fetch_add(1);
    if (i >= specs.size()) return std::nullopt;
    return Task{&specs[i], static_cast<std::int64_t>(i + 1)};
  };
}

TEST(ThreadExecutor, RunsEverythingWhenTheSystemRefusesThreads) {
  std::atomic<int> started{0};
  const ThreadStarter refuse_after_two = [&](std::function<void()> fn) {
    if (started.fetch_add(1) >= 2)
      throw std::system_error(std::make_error_code(std::errc::resource_unavailable_try_again));
    return std::thread(std::move(fn));
  };
  std::vector<RunSpec> specs(50);
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  make_thread_executor(5000, refuse_after_two)->execute(tasks(specs, next), [&](const Task&) { ++done; });
  EXPECT_EQ(done.load(), 50);
  EXPECT_EQ(started.load(), 3);  // two threads and the refused third; the caller's thread worked too
}

// Jobs begun of 100 when the 10th throws bad_alloc on `threads` threads, each job lasting `job`; the
// throw must reach the caller.
int jobs_begun_when_the_tenth_throws(unsigned threads, std::chrono::milliseconds job) {
  std::vector<RunSpec> specs(100);
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  EXPECT_THROW(make_thread_executor(threads)->execute(tasks(specs, next),
                                                      [&](const Task&) {
                                                        if (++done == 10) throw std::bad_alloc();
                                                        std::this_thread::sleep_for(job);
                                                      }),
               std::bad_alloc);
  return done.load();
}

TEST(ThreadExecutor, AJobThatThrowsStopsTheOthersAndIsRethrownAfterTheJoin) {
  // One thread: nothing after the failing job.
  EXPECT_EQ(jobs_begun_when_the_tenth_throws(1, std::chrono::milliseconds(0)), 10);
  // Four threads: the others stop taking jobs. Each job lasts 1 ms, so the 90 jobs left would take
  // the three others 30 ms, against the microseconds of the throw (with instant jobs the others
  // could finish all 100 before the failure is seen: this test failed so, at random, before).
  EXPECT_LT(jobs_begun_when_the_tenth_throws(4, std::chrono::milliseconds(1)), 40);
}
