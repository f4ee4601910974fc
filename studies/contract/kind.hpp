// A study kind turns one resolved run spec into results (docs/architecture.md#a-run-from-study-file-to-rows).
// Kinds build their objective from core, call an optimizer when they have one, and stream what they produce
// to the Recorder. Kinds never touch SQLite: the runner's single writer does.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "db/quantities.hpp"
#include "db/records.hpp"
#include "studies/contract/evaluation_services.hpp"

namespace beamride::studies {

// One run: a variant × one point of the matrix × one seed, fully resolved.
struct RunSpec {
  std::string study;  // study name
  std::string kind;
  std::string variant;  // "" when the study has no variants
  std::uint64_t seed = 0;
  nlohmann::json matrix = nlohmann::json::object();  // this run's matrix values, by key
  nlohmann::json params = nlohmann::json::object();  // study parameters ⊕ variant ⊕ matrix values
  std::string run_key;    // hash of the canonical JSON of {kind, variant, params, seed}
  std::size_t index = 0;  // position in the expansion
};

// Where a kind streams its results. Implementations are thread-safe per run; rows are buffered
// and written by the single DB writer. A run becomes 'complete' only with its last rows.
class Recorder {
 public:
  virtual ~Recorder() = default;
  virtual void metric(const std::string& name, double value) = 0;
  virtual void text_metric(const std::string& name, const std::string& value) = 0;
  virtual void evaluation(const db::EvaluationRow& row) = 0;  // run_id is filled in
  virtual void trajectory(const db::TrajectoryRow& row) = 0;
  virtual void series(const std::string& name, std::int64_t i, double t, double value) = 0;
  virtual void artifact(const db::ArtifactRow& row) = 0;
  // True once the user asked to stop (Ctrl-C): long kinds check it and throw Interrupted.
  virtual bool stop_requested() const = 0;
  // The runner's services for expensive evaluations (evaluation_services.hpp); nullptr when the
  // runner offers none.
  virtual EvaluationCache* evaluation_cache() { return nullptr; }
  virtual TaskPool* task_pool() { return nullptr; }
};

struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

class StudyKind {
 public:
  virtual ~StudyKind() = default;
  virtual std::string name() const = 0;
  // The kind's parameters as a JSON Schema object ({"type":"object","properties":…,"required":…})
  // — usually embedded_schema("<kind>.schema.json").
  virtual const nlohmann::json& schema() const = 0;
  // Every metric and series its runs record, with unit and meaning (db/quantities.hpp): the
  // recorder fails a run that records a name not in the list.
  virtual const db::Quantities& quantities() const = 0;
  // Checks what a schema cannot (files exist, cross-field rules); throws InputError.
  virtual void check(const RunSpec&) const {}
  // A kind whose runs are not the study's matrix points themselves turns one expanded run (already
  // valid against schema()) into the runs it stands for: each point's params replace the run's and
  // its matrix values are added to the run's (datamap: one run per distinct node of the map).
  // Empty (the default): the run is kept as it is. Throws InputError for what it cannot expand.
  struct RunPoint {
    nlohmann::json params;
    nlohmann::json matrix = nlohmann::json::object();
  };
  virtual std::vector<RunPoint> expand(const RunSpec&) const { return {}; }
  // How many runs expand() makes of this run (1 when it keeps the run), without building them: the
  // study's run limit is checked against the expanded total before anything is expanded. A kind
  // that overrides expand() overrides this too; throws InputError as expand() does.
  virtual std::size_t count(const RunSpec&) const { return 1; }
  virtual void execute(const RunSpec& spec, Recorder& recorder) const = 0;
  // One task of a TaskPool batch this kind started (an evaluation), on any thread or MPI rank:
  // threads is the flow-solver threads it may use, stop() turns true when the run is to stop.
  // Never called for kinds that start none; the default throws std::logic_error.
  virtual nlohmann::json run_task(const nlohmann::json& task, unsigned threads,
                                  const std::function<bool()>& stop) const;
  // True for a kind whose runs hand their expensive work to the TaskPool (pulse_design): under
  // mpirun its runs execute on rank 0 and the worker ranks run their tasks (studies/run/mpi_runner.cpp).
  virtual bool starts_tasks() const { return false; }
};

// Declarations for quantities(): a numeric metric, a text metric, a series (name or pattern).
namespace declare {
inline db::Quantity number(std::string name, std::string unit, std::string description) {
  return {db::Quantity::Type::number, std::move(name), std::move(unit), std::move(description)};
}
inline db::Quantity text(std::string name, std::string description) {
  return {db::Quantity::Type::text, std::move(name), "", std::move(description)};
}
inline db::Quantity series(std::string name, std::string unit, std::string description) {
  return {db::Quantity::Type::series, std::move(name), std::move(unit), std::move(description)};
}
}  // namespace declare

// The registry of kinds (the table in studies/kinds/registry.cpp).
const StudyKind* find_kind(const std::string& name);
std::vector<std::string> kind_names();

}  // namespace beamride::studies
