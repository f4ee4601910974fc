// Reading the files a user hands to beamride (study, vehicle, data-map, flow-solver and optics cases)
// and parsing their JSON, with the limits that keep hostile input from crashing or exhausting the
// process. Every refusal is an InputError naming the file (exit status 2).
//
// Limits (README, "Limits"):
// - a regular file (a directory, FIFO, socket or device is refused: /dev/zero would read forever and
//   a FIFO would block), readable, at most kMaxInputFileBytes;
// - JSON nested at most kMaxJsonDepth arrays/objects deep (deeper documents would exhaust the stack
//   of every recursive consumer), no object with the same key twice (JSON allows it, but which
//   value wins is unspecified and a silent winner hides typos), no NaN/Infinity literal and no number
//   overflowing a double (both are reported at their JSON path by the validator, see validator.hpp).
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

namespace beamride::studies {

inline constexpr std::size_t kMaxInputFileBytes = std::size_t{256} << 20;  // 256 MiB
inline constexpr int kMaxJsonDepth = 64;
// What a NaN/Infinity literal or an overflowing number becomes after parsing: this prefix, then the
// literal as written.
inline constexpr char kNonFiniteMarker[] =
    "\x01"
    "beamride-nonfinite:";

// The whole file, or InputError(path): missing, not a regular file, unreadable, too large, or a
// name the system refuses (too long). `what` says what the file is for ("a study file").
std::string read_input_file(const std::string& path, const std::string& what = "a readable file");

// True when `path` names something that exists; false for a missing file and for names the system
// cannot look up (too long, …). Never throws, unlike std::filesystem::exists.
bool path_exists(const std::string& path);

// Parses JSON text within the limits above; InputError(source) otherwise. NaN, Infinity and
// overflowing numbers come back as marker strings that validate() reports at their JSON path.
nlohmann::json parse_json_text(const std::string& text, const std::string& source);

// read_input_file + parse_json_text.
nlohmann::json load_json_file(const std::string& path);

}  // namespace beamride::studies
