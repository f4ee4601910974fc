// Study files (docs/architecture.md#a-run-from-study-file-to-rows): load, validate against the common schema
// and the kind's schema, expand matrix × variants × seeds into run specs with stable run keys.
//
// Expansion rules: a run's params are the study's top-level kind parameters, then the variant's
// fields replace those of the same name (whole values, no deep merge), then the matrix values.
// Order: variants (file order) × matrix (keys sorted, values in file order, last key fastest) × seeds.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "studies/contract/kind.hpp"

namespace beamride::studies {

struct Study {
  std::string name, kind, description;
  std::string source_path;  // as given on the command line
  std::string file_sha256;  // of the file's bytes
  nlohmann::json definition;
  std::vector<RunSpec> runs;
  const StudyKind* kind_impl = nullptr;
};

// What a study may expand to (README, "Limits"): at most max_runs runs (`--max-runs` raises it), and
// an estimate of the expansion's memory within the machine's (studies/files/memory.hpp). Both are
// checked from the sizes of the lists before anything is expanded.
inline constexpr std::size_t kDefaultMaxRuns = 100'000;
struct StudyLimits {
  std::size_t max_runs = kDefaultMaxRuns;
};

// Throws InputError naming every problem found (paths are JSON pointers into the file). Every file
// a run names (the schema marks such parameters "x-beamride-file": "vehicle" | "impulse-map") is
// loaded and checked, once per file (studies/files/file_cache.hpp), then the kind's own check runs.
Study load_study(const std::string& path, const StudyLimits& limits = {});
Study parse_study(const nlohmann::json& doc, const std::string& source, const std::string& file_sha256,
                  const StudyLimits& limits = {});

// The fields of files/study.schema.json that every study has (name, kind, description, matrix,
// variants, seeds); the others are the kind's parameters.
bool is_common_field(const std::string& key);

std::string sha256_hex(const std::string& bytes);
// run_key = sha256 of the canonical JSON of {kind, variant, params, seed}, first 32 hex digits.
std::string make_run_key(const std::string& kind, const std::string& variant, const nlohmann::json& params,
                         std::uint64_t seed);

}  // namespace beamride::studies
