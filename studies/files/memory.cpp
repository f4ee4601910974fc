#include "studies/files/memory.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "studies/files/input_error.hpp"

namespace beamride::studies {

namespace {

std::optional<std::uint64_t> read_limit_file(const char* path) {
  std::ifstream in(path);
  std::string text;
  if (!(in >> text) || text == "max") return std::nullopt;
  std::uint64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || v == 0) return std::nullopt;
  return v;
}

}  // namespace

std::uint64_t memory_limit_bytes() {
  std::uint64_t limit = UINT64_MAX;
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page > 0) limit = static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page);
  for (const char* f : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"})
    if (auto v = read_limit_file(f)) limit = std::min(limit, *v);
  rlimit rl{};
  if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY)
    limit = std::min<std::uint64_t>(limit, rl.rlim_cur);
  return limit == 0 || limit == UINT64_MAX ? std::uint64_t{1} << 32 : limit;
}

std::optional<std::uint64_t> parse_byte_size(const std::string& text) {
  std::size_t end = 0;
  while (end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '.' ||
                               ((text[end] == 'e' || text[end] == 'E') && end > 0) ||
                               ((text[end] == '+' || text[end] == '-') && end > 0 &&
                                (text[end - 1] == 'e' || text[end - 1] == 'E'))))
    ++end;
  double x = 0;
  const auto r = std::from_chars(text.data(), text.data() + end, x);
  if (end == 0 || r.ec != std::errc() || r.ptr != text.data() + end) return std::nullopt;
  std::string unit = text.substr(end);
  for (auto& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (unit.size() == 3 && unit.ends_with("IB")) unit.resize(1);
  if (unit.size() == 2 && unit.ends_with("B")) unit.resize(1);
  double scale = 1;
  if (unit == "K")
    scale = 1024.0;
  else if (unit == "M")
    scale = 1024.0 * 1024;
  else if (unit == "G")
    scale = 1024.0 * 1024 * 1024;
  else if (unit == "T")
    scale = 1024.0 * 1024 * 1024 * 1024;
  else if (!unit.empty() && unit != "B")
    return std::nullopt;
  const double bytes = x * scale;
  if (!(bytes >= 1) || !std::isfinite(bytes) || bytes > 1.8e19) return std::nullopt;
  return static_cast<std::uint64_t>(bytes);
}

std::string byte_size_text(std::uint64_t bytes) {
  char buf[64];
  if (bytes >= (std::uint64_t{1} << 30))
    std::snprintf(buf, sizeof buf, "%.1f GiB", bytes / 1073741824.0);
  else if (bytes >= (std::uint64_t{1} << 20))
    std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / 1048576.0);
  else
    std::snprintf(buf, sizeof buf, "%llu bytes", static_cast<unsigned long long>(bytes));
  return buf;
}

bool overcommit_allowed() {
  const char* v = std::getenv(kAllowOvercommitVariable);
  return v && std::string(v) == "1";
}

double case_memory_limit_bytes(std::optional<double> requested, double fallback, const std::string& source,
                               const std::string& field, const std::string& requested_text) {
  const double machine = static_cast<double>(memory_limit_bytes());
  if (!requested) return std::min(fallback, machine);
  if (*requested > machine && !overcommit_allowed())
    throw InputError(source, InputIssue{field,
                                        "at most this machine's memory, " +
                                            byte_size_text(static_cast<std::uint64_t>(machine)) + " (" +
                                            kAllowOvercommitVariable + "=1 in the environment allows more)",
                                        requested_text});
  return *requested;
}

}  // namespace beamride::studies
