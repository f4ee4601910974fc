// How much memory this process may use, and sizes written by people ("4G", "512M", "1.5e9").
// Used to refuse work whose memory estimate cannot fit (a study's expansion, a flow-solver grid)
// before anything is allocated.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace beamride::studies {

// The smallest of: physical memory, the cgroup (v2 memory.max, v1 limit_in_bytes) limit and
// RLIMIT_AS. Never 0.
std::uint64_t memory_limit_bytes();

// "4G", "4GiB", "512M", "100k", "123" (bytes) or "1.5e9": binary multiples (k = 1024). Nothing for
// text that is not a whole size > 0.
std::optional<std::uint64_t> parse_byte_size(const std::string& text);

// "1.5 GiB", "12 MiB", "800 bytes".
std::string byte_size_text(std::uint64_t bytes);

// The environment variable that lets a case ask for more memory than memory_limit_bytes() (swap, a
// machine whose limit is read wrong): "1" allows it (README, "Limits").
inline constexpr const char* kAllowOvercommitVariable = "BEAMRIDE_ALLOW_OVERCOMMIT";
bool overcommit_allowed();

// The memory limit of a flow case: `requested` (bytes: a case's max_memory_GB, a --max-memory
// flag) when given, else min(fallback, memory_limit_bytes()). A request above memory_limit_bytes()
// throws InputError (source, at `field`, `requested_text` as written) unless overcommit_allowed().
double case_memory_limit_bytes(std::optional<double> requested, double fallback, const std::string& source,
                               const std::string& field, const std::string& requested_text);

}  // namespace beamride::studies
