// Merging results databases (`beamride merge OUT.db IN.db…`): the shards of a study run as a job
// array (`beamride run --shard K/N --db shard-K.db`) become one database.
//
// Rules (docs/database.md, *Shards and merging*):
// - Studies are matched by name; a study present in more than one database (OUT included) must
//   have the same study-file hash everywhere, else nothing is written (MergeRefused).
// - Of each run key the most complete run is kept: complete > failed > interrupted > running; on a
//   tie the run already in OUT (or from the earlier input) stays. A run kept from an input comes
//   with all its rows (parameters, metrics, evaluations, trajectory, series, artifacts); a run that
//   was still 'running' in an input arrives 'interrupted', so the next `beamride run` on OUT redoes
//   it.
// - Merging is idempotent: merging the same inputs again changes nothing.
// - Each study's status is recomputed from its runs: complete when every run of the study file
//   (studies.runs_expected) is complete, failed when some failed and the rest are complete,
//   interrupted otherwise.
// Inputs are read only; one written by an older beamride is migrated in a temporary copy.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace beamride::db {

struct MergeRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct MergeSummary {
  std::size_t studies = 0;              // studies in OUT after the merge
  std::size_t runs_added = 0;           // keys OUT did not have
  std::size_t runs_replaced = 0;        // runs of OUT replaced by a more complete one
  std::size_t runs_kept = 0;            // runs of an input not taken (OUT's was as complete)
  std::size_t complete = 0, total = 0;  // runs in OUT that are complete, and all runs in OUT
};

MergeSummary merge_databases(const std::string& out, const std::vector<std::string>& inputs);

}  // namespace beamride::db
