// The registry of study kinds. A new kind is one file in studies/kinds/ and one line here.
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "studies/kind.hpp"
#include "studies/schema/validator.hpp"

namespace beamride {
const std::map<std::string, std::string_view>& embedded_files();  // generated
}

namespace beamride::studies {

std::unique_ptr<StudyKind> make_scaling_theory_kind();
std::unique_ptr<StudyKind> make_optimizer_benchmark_kind();
std::unique_ptr<StudyKind> make_optics_kind();
std::unique_ptr<StudyKind> make_flight_kind();
std::unique_ptr<StudyKind> make_reference_area_scaling_kind();

namespace {
const std::map<std::string, std::unique_ptr<StudyKind>>& kinds() {
  static const auto registry = [] {
    std::map<std::string, std::unique_ptr<StudyKind>> m;
    auto add = [&](std::unique_ptr<StudyKind> k) { m.emplace(k->name(), std::move(k)); };
    add(make_scaling_theory_kind());
    add(make_optimizer_benchmark_kind());
    add(make_optics_kind());
    add(make_flight_kind());
    add(make_reference_area_scaling_kind());
    return m;
  }();
  return registry;
}
}  // namespace

const StudyKind* find_kind(const std::string& name) {
  auto it = kinds().find(name);
  return it == kinds().end() ? nullptr : it->second.get();
}

std::vector<std::string> kind_names() {
  std::vector<std::string> out;
  for (const auto& [name, _] : kinds()) out.push_back(name);
  return out;
}

const nlohmann::json& embedded_schema(const std::string& file_name) {
  static std::mutex mutex;
  static std::map<std::string, nlohmann::json> parsed;
  std::lock_guard lock(mutex);
  auto it = parsed.find(file_name);
  if (it != parsed.end()) return it->second;
  const auto& files = embedded_files();
  auto f = files.find(file_name);
  if (f == files.end()) throw std::logic_error("no embedded schema " + file_name);
  return parsed.emplace(file_name, nlohmann::json::parse(f->second)).first->second;
}

}  // namespace beamride::studies
