#include "studies/files/study.hpp"

#include <openssl/evp.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_set>

#include "optimizers/nearest_names.hpp"
#include "studies/files/file_cache.hpp"
#include "studies/files/impulse_map_file.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/input_file.hpp"
#include "studies/files/memory.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/validator.hpp"
#include "studies/files/vehicle_file.hpp"

namespace beamride::studies {

using nlohmann::json;

namespace {

// The fields of every study file (files/study.schema.json); the others are the kind's parameters.
const std::set<std::string> kCommonFields = {"name", "kind", "description", "matrix", "variants", "seeds"};

// Validates one kind parameter (top level, a matrix value or a variant field) against the
// kind's schema for that property.
void check_param(const json& kind_schema, const std::string& key, const json& value, const std::string& path,
                 std::vector<InputIssue>& issues) {
  const auto& props = kind_schema.at("properties");
  if (!props.contains(key)) {
    std::string known;
    std::vector<std::string> names;
    for (const auto& [k, _] : props.items()) known += (known.empty() ? "" : ", ") + k, names.push_back(k);
    if (std::count(path.begin(), path.end(), '/') == 1)  // the top level: the common fields too
      names.insert(names.end(), kCommonFields.begin(), kCommonFields.end());
    issues.push_back({path, "a parameter of this kind (" + known + ")",
                      "unknown field '" + key + "'" + opt::did_you_mean(key, names)});
    return;
  }
  auto sub = validate(props.at(key), value, path, &kind_schema);
  issues.insert(issues.end(), sub.begin(), sub.end());
}

std::string describe_run(const RunSpec& r) {
  std::string s = r.variant.empty() ? "" : "variant " + r.variant + ", ";
  for (const auto& [k, v] : r.matrix.items()) s += k + "=" + v.dump() + ", ";
  return s + "seed " + std::to_string(r.seed);
}

// A run's parameter path ("/optimizer/algorithm") as a path into the study file: under the run's
// variant or matrix entry when the parameter comes from there, else at the top level.
std::string path_in_study(const json& doc, const RunSpec& r, const std::string& param_path) {
  if (param_path.empty() || param_path[0] != '/') return param_path;
  const std::string key = param_path.substr(1, param_path.find('/', 1) - 1);
  const json variants = doc.value("variants", json::array());
  for (std::size_t i = 0; i < variants.size(); ++i)
    if (variants[i].value("name", "") == r.variant && variants[i].contains(key))
      return "/variants/" + std::to_string(i) + param_path;
  const json matrix = doc.value("matrix", json::object());
  if (matrix.contains(key) && r.matrix.contains(key))
    for (std::size_t i = 0; i < matrix[key].size(); ++i)
      if (matrix[key][i] == r.matrix[key])
        return "/matrix/" + key + "/" + std::to_string(i) + param_path.substr(1 + key.size());
  return param_path;
}

// The parameters whose value names a file, from the kind schema's "x-beamride-file" annotations.
std::vector<std::pair<std::string, std::string>> file_parameters(const json& kind_schema) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [key, prop] : kind_schema.at("properties").items())
    if (prop.is_object() && prop.contains("x-beamride-file"))
      out.emplace_back(key, prop.at("x-beamride-file").get<std::string>());
  return out;
}

// Loads (once per file, cached) and checks every file the run names; a problem is reported at the
// parameter ("/map"), with the file and the path inside it.
void check_files(const std::vector<std::pair<std::string, std::string>>& file_params, const RunSpec& r) {
  for (const auto& param : file_params) {
    const std::string& key = param.first;
    const std::string& type = param.second;  // a reference, not a binding: the lambda captures it
    if (!r.params.contains(key) || !r.params.at(key).is_string()) continue;
    const std::string name = r.params.at(key).get<std::string>();
    load_at_field("/" + key, [&] {
      if (type == "vehicle")
        shared_vehicle(name);
      else if (type == "impulse-map")
        shared_impulse_map(name);
      else
        throw std::logic_error("unknown x-beamride-file type '" + type + "'");
      return 0;
    });
  }
}

// a * b, or nothing when it overflows.
std::optional<std::size_t> multiply(std::size_t a, std::size_t b) {
  std::size_t p = 0;
  if (__builtin_mul_overflow(a, b, &p)) return std::nullopt;
  return p;
}

// The study's shape from the sizes of its lists ("2 variant(s) x 3 (mass_kg) x 1 seed(s)"), the runs
// it has before its kind expands them (nothing when the product overflows) and the longest text of
// one run's parameters.
struct StudyShape {
  std::optional<std::size_t> runs;
  std::string text;
  std::size_t param_text = 0;
};
StudyShape study_shape(const json& base, const json& variants, const json& matrix, std::size_t seeds) {
  StudyShape s;
  s.runs = std::max<std::size_t>(1, variants.size());
  s.text = std::to_string(std::max<std::size_t>(1, variants.size())) + " variant(s)";
  s.param_text = base.dump().size();
  std::size_t variant_text = 0;
  for (const auto& v : variants) variant_text = std::max(variant_text, v.dump().size());
  s.param_text += variant_text;
  for (const auto& [key, values] : matrix.items()) {
    s.runs = s.runs ? multiply(*s.runs, values.size()) : std::nullopt;
    s.text += " x " + std::to_string(values.size()) + " (" + key + ")";
    std::size_t longest = 0;
    for (const auto& v : values) longest = std::max(longest, v.dump().size());
    s.param_text += key.size() + longest;
  }
  s.runs = s.runs ? multiply(*s.runs, seeds) : std::nullopt;
  s.text += " x " + std::to_string(seeds) + " seed(s)";
  return s;
}

// Refuses a study of more runs than the limit or whose runs would not fit in memory. One run holds
// its parameters as a JSON object (base ⊕ variant ⊕ matrix point): about 8 bytes of memory per byte
// of their text (nlohmann::json's map nodes and strings, measured: docs in README, "Limits"), plus
// ~1 KiB of run key, labels and bookkeeping. `runs` is nothing when the count overflows.
void check_size(std::optional<std::size_t> runs, const StudyShape& shape, const StudyLimits& limits,
                std::vector<InputIssue>& issues) {
  if (!runs || *runs > limits.max_runs) {
    issues.push_back(
        {"",
         "a study of at most " + std::to_string(limits.max_runs) + " runs (--max-runs N raises the limit)",
         (runs ? std::to_string(*runs) : std::string("more than 2^64")) + " runs = " + shape.text});
    return;
  }
  const double estimate = static_cast<double>(*runs) * (1024.0 + 8.0 * static_cast<double>(shape.param_text));
  const double allowed = 0.5 * static_cast<double>(memory_limit_bytes());
  if (estimate > allowed)
    issues.push_back({"",
                      "a study whose runs fit in half of this machine's memory (" +
                          byte_size_text(static_cast<std::uint64_t>(allowed)) + ")",
                      std::to_string(*runs) + " runs needing about " +
                          byte_size_text(static_cast<std::uint64_t>(estimate)) + " (" + shape.text + ")"});
}

// One point of the expansion (a variant × a matrix point; its seeds share it) before its runs are
// built: its parameters, their problems, and how many runs the kind makes of it.
struct Point {
  std::string variant;
  json matrix, params;
  std::vector<InputIssue> issues;  // schema problems (the point is not expanded) or the kind's
  bool valid = false;              // against the kind's schema: expand() may read it
  std::size_t runs = 1;
};

}  // namespace

bool is_common_field(const std::string& key) {
  return kCommonFields.count(key) > 0;
}

std::string sha256_hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &len, EVP_sha256(), nullptr);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < len; ++i) {
    out += hex[digest[i] >> 4];
    out += hex[digest[i] & 15];
  }
  return out;
}

std::string cache_key(const std::string& kind, const nlohmann::json& inputs,
                      const std::string& code_version) {
  const nlohmann::json canonical = {{"kind", kind}, {"inputs", inputs}, {"code_version", code_version}};
  return sha256_hex(canonical.dump());
}

std::string make_run_key(const std::string& kind, const std::string& variant, const json& params,
                         std::uint64_t seed) {
  // The dump of {"kind", "params", "seed", "variant"}: nlohmann::json objects are key-sorted, so
  // dump() is canonical; written out here to avoid copying params into a new object.
  std::string canonical = "{\"kind\":" + json(kind).dump() + ",\"params\":" + params.dump() +
                          ",\"seed\":" + std::to_string(seed) + ",\"variant\":" + json(variant).dump() + "}";
  return sha256_hex(canonical).substr(0, 32);
}

Study parse_study(const json& doc, const std::string& source, const std::string& file_sha256,
                  const StudyLimits& limits) {
  const FileScope files;  // the files the study names are read once for all its runs
  std::vector<InputIssue> issues = validate(embedded_schema("study.schema.json"), doc);
  if (!issues.empty() || !doc.is_object()) {
    if (issues.empty()) issues.push_back({"", "an object", describe(doc)});
    throw InputError(source, issues);
  }
  Study study;
  study.name = doc.at("name").get<std::string>();
  study.kind = doc.at("kind").get<std::string>();
  study.description = doc.value("description", "");
  study.source_path = source;
  study.file_sha256 = file_sha256;
  study.definition = doc;
  study.kind_impl = find_kind(study.kind);
  if (!study.kind_impl) {
    std::string known;
    for (const auto& k : kind_names()) known += (known.empty() ? "" : ", ") + k;
    throw InputError(source,
                     InputIssue{"/kind", "one of " + known,
                                describe(doc.at("kind")) + opt::did_you_mean(study.kind, kind_names())});
  }
  const json& ks = study.kind_impl->schema();

  // Top-level kind parameters.
  json base = json::object();
  for (const auto& [key, value] : doc.items()) {
    if (is_common_field(key)) continue;
    check_param(ks, key, value, "/" + key, issues);
    base[key] = value;
  }
  // Matrix values.
  const json matrix = doc.value("matrix", json::object());
  for (const auto& [key, values] : matrix.items())
    for (std::size_t i = 0; i < values.size(); ++i)
      check_param(ks, key, values[i], "/matrix/" + key + "/" + std::to_string(i), issues);
  // Variants.
  json variants = doc.value("variants", json::array());
  std::set<std::string> names;
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const auto& v = variants[i];
    const std::string name = v.at("name").get<std::string>();
    if (!names.insert(name).second)
      issues.push_back(
          {"/variants/" + std::to_string(i) + "/name", "a unique variant name", describe(v.at("name"))});
    for (const auto& [key, value] : v.items()) {
      if (key == "name" || key == "description") continue;
      if (matrix.contains(key))
        issues.push_back({"/variants/" + std::to_string(i) + "/" + key, "no field that the matrix also sets",
                          "'" + key + "'"});
      else
        check_param(ks, key, value, "/variants/" + std::to_string(i) + "/" + key, issues);
    }
  }
  // Required parameters must come from somewhere for every run.
  for (const auto& req : ks.value("required", json::array())) {
    const std::string key = req.get<std::string>();
    if (base.contains(key) || matrix.contains(key)) continue;
    bool in_all = !variants.empty();
    for (const auto& v : variants) in_all = in_all && v.contains(key);
    if (!in_all)
      issues.push_back({"/" + key, "a value (required parameter of kind " + study.kind + ")", "nothing"});
  }
  if (!issues.empty()) throw InputError(source, issues);

  // Expansion: the list sizes first (a lower bound: a kind's expansion only adds runs), then every
  // point's count of runs (StudyKind::count), both before a run is built.
  std::vector<std::uint64_t> seeds;
  for (const auto& s : doc.value("seeds", json::array({1}))) seeds.push_back(s.get<std::uint64_t>());
  const StudyShape shape = study_shape(base, variants, matrix, seeds.size());
  check_size(shape.runs, shape, limits, issues);
  if (!issues.empty()) throw InputError(source, issues);
  if (variants.empty()) variants.push_back(json{{"name", ""}});
  std::vector<std::string> keys;
  for (const auto& [k, _] : matrix.items()) keys.push_back(k);
  auto spec = [&](const Point& p, std::uint64_t seed) {
    RunSpec r;
    r.study = study.name;
    r.kind = study.kind;
    r.variant = p.variant;
    r.seed = seed;
    r.matrix = p.matrix;
    r.params = p.params;
    r.run_key = make_run_key(r.kind, r.variant, r.params, r.seed);
    return r;
  };
  std::vector<Point> points;
  std::optional<std::size_t> total = 0;
  for (const auto& v : variants) {
    json vparams = base;
    for (const auto& [key, value] : v.items())
      if (key != "name" && key != "description") vparams[key] = value;
    std::vector<std::size_t> idx(keys.size(), 0);
    // Odometer over the matrix, last key fastest.
    auto advance = [&] {
      for (std::size_t k = keys.size(); k-- > 0;) {
        if (++idx[k] < matrix[keys[k]].size()) return true;
        idx[k] = 0;
      }
      return false;
    };
    do {
      Point p;
      p.variant = v.at("name").get<std::string>();
      p.matrix = json::object();
      p.params = vparams;
      for (std::size_t k = 0; k < keys.size(); ++k) {
        p.matrix[keys[k]] = matrix[keys[k]][idx[k]];
        p.params[keys[k]] = matrix[keys[k]][idx[k]];
      }
      // The seeds of a point share its parameters: validated, counted, expanded and checked once (no
      // kind's count, expand or check reads the seed), reported at the first seed's run.
      const RunSpec first = spec(p, seeds.front());
      p.issues = validate(ks, p.params, "", &ks);
      p.valid = p.issues.empty();
      for (auto& issue : p.issues) {
        issue.path = path_in_study(doc, first, issue.path);
        issue.expected += " (in the run " + describe_run(first) + ")";
      }
      if (p.valid) {
        try {
          p.runs = std::max<std::size_t>(1, study.kind_impl->count(first));
        } catch (const InputError& e) {
          for (InputIssue issue : e.issues()) {
            issue.path = path_in_study(doc, first, issue.path);
            p.issues.push_back(issue);
          }
        }
      }
      const auto n = multiply(p.runs, seeds.size());
      total = total && n && *total <= SIZE_MAX - *n ? std::optional<std::size_t>(*total + *n) : std::nullopt;
      points.push_back(std::move(p));
    } while (advance());
  }
  for (const Point& p : points) issues.insert(issues.end(), p.issues.begin(), p.issues.end());
  if (!issues.empty()) throw InputError(source, issues);
  if (total != shape.runs) {
    StudyShape expanded = shape;
    expanded.text += ", expanded by kind " + study.kind;
    check_size(total, expanded, limits, issues);
    if (!issues.empty()) throw InputError(source, issues);
  }
  std::unordered_set<std::string> seen_keys;
  std::vector<std::size_t> to_check;  // runs whose files and kind checks stand for their point
  study.runs.reserve(*total);
  for (Point& p : points) {
    std::vector<StudyKind::RunPoint> runs_of_point;
    bool first_seed = true;
    for (std::uint64_t seed : seeds) {
      RunSpec r = spec(p, seed);
      if (first_seed) {
        try {
          runs_of_point = study.kind_impl->expand(r);
        } catch (const InputError& e) {
          for (InputIssue issue : e.issues()) {
            issue.path = path_in_study(doc, r, issue.path);
            issues.push_back(issue);
          }
        }
      }
      std::vector<RunSpec> expanded;
      for (const auto& q : runs_of_point) {
        RunSpec x = r;
        x.params = q.params;
        for (const auto& [k, v] : q.matrix.items()) x.matrix[k] = v;
        x.run_key = make_run_key(x.kind, x.variant, x.params, x.seed);
        expanded.push_back(std::move(x));
      }
      if (expanded.empty()) expanded.push_back(std::move(r));
      for (RunSpec& x : expanded) {
        x.index = study.runs.size();
        if (!seen_keys.insert(x.run_key).second)
          issues.push_back({"", "runs that differ", "two identical runs (" + describe_run(x) + ")"});
        if (first_seed) to_check.push_back(x.index);
        study.runs.push_back(std::move(x));
      }
      first_seed = false;
    }
    p.params = json();  // the runs hold it now
  }
  if (!issues.empty()) throw InputError(source, issues);
  const auto file_params = file_parameters(ks);
  for (std::size_t index : to_check) {  // the first seed's runs of each point: the others are the same
    const RunSpec& r = study.runs[index];
    try {
      check_files(file_params, r);
      study.kind_impl->check(r);
    } catch (const InputError& e) {
      std::vector<InputIssue> located = e.issues();
      for (auto& issue : located) {
        issue.path = path_in_study(doc, r, issue.path);
        issue.expected += " (in the run " + describe_run(r) + ")";
      }
      throw InputError(source, located);
    }
  }
  return study;
}

Study load_study(const std::string& path, const StudyLimits& limits) {
  const std::string bytes = read_input_file(path, "a readable study file");
  return parse_study(parse_json_text(bytes, path), path, sha256_hex(bytes), limits);
}

}  // namespace beamride::studies
