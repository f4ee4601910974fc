#include "studies/run/run_session.hpp"

#include <fmt/core.h>

#include <charconv>
#include <set>
#include <thread>

#include "db/database.hpp"
#include "studies/run/run_recorder.hpp"

namespace beamride::studies {

namespace {
constexpr std::size_t kMaxBatch = 4096;
constexpr auto kFastBatch = std::chrono::milliseconds(200);  // a batch used up faster than this doubles
constexpr auto kPoll = std::chrono::milliseconds(500);       // runs held elsewhere are looked at this often
}  // namespace

bool in_shard(const std::string& run_key, const Shard& shard) {
  if (shard.count <= 1) return true;
  std::uint64_t h = 0;
  const char* end = run_key.data() + std::min<std::size_t>(16, run_key.size());
  std::from_chars(run_key.data(), end, h, 16);
  return h % shard.count == shard.index;
}

RunSession::RunSession(db::Writer& writer, const Study& study, const RunOptions& opt, std::size_t workers)
    : writer_(writer),
      study_(study),
      stop_(opt.stop),
      batch_(std::max<std::size_t>(1, workers)),
      min_batch_(batch_) {
  // --fresh with --shard deletes only the shard's runs: the other tasks of a job array keep theirs.
  std::set<std::string> shard_keys;
  if (opt.fresh && opt.shard.count > 1)
    for (const auto& r : study.runs)
      if (in_shard(r.run_key, opt.shard)) shard_keys.insert(r.run_key);
  study_id_ =
      writer.open_study({study.name, study.kind, study.description, study.source_path, study.file_sha256,
                         study.definition.dump(), static_cast<std::int64_t>(study.runs.size())},
                        opt.fresh, opt.shard.count > 1 ? &shard_keys : nullptr);
  seen_ = writer.run_states(study_id_);
  for (const auto& r : study.runs) {
    if (!in_shard(r.run_key, opt.shard)) continue;
    ++summary_.total;
    auto it = seen_.find(r.run_key);
    if (it != seen_.end() && it->second.status == "complete")
      ++summary_.skipped;
    else
      todo_.push_back(&r);
  }
}

void RunSession::claim(std::vector<const RunSpec*> specs) {
  std::vector<db::RunRecord> records;
  std::vector<db::RunState> seen;
  records.reserve(specs.size());
  seen.reserve(specs.size());
  const std::string worker = db::host_name();
  for (const RunSpec* s : specs) {
    records.push_back(run_record(*s, study_.file_sha256, worker));
    auto it = seen_.find(s->run_key);
    seen.push_back(it == seen_.end() ? db::RunState{} : it->second);
  }
  const auto claims = writer_.claim_runs(study_id_, records, seen);
  for (std::size_t i = 0; i < specs.size(); ++i) {
    switch (claims[i].outcome) {
      case db::ClaimOutcome::claimed:
        ready_.push_back({specs[i], claims[i].run_id});
        break;
      case db::ClaimOutcome::held:
        waiting_.push_back(specs[i]);
        break;
      case db::ClaimOutcome::complete:
      case db::ClaimOutcome::done:
        ++summary_.elsewhere;
        break;
    }
  }
}

std::optional<Task> RunSession::next(bool wait) {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (stop_ && stop_->load()) return std::nullopt;
    if (!ready_.empty()) {
      Task t = ready_.front();
      ready_.pop_front();
      return t;
    }
    const auto now = std::chrono::steady_clock::now();
    if (cursor_ < todo_.size()) {
      // Trivial runs use up a batch at once: claim more at a time; slow runs keep batches small.
      if (last_claim_ != std::chrono::steady_clock::time_point{}) {
        if (now - last_claim_ < kFastBatch)
          batch_ = std::min(kMaxBatch, batch_ * 2);
        else
          batch_ = std::max(min_batch_, batch_ / 2);
      }
      last_claim_ = now;
      const std::size_t n = std::min(batch_, todo_.size() - cursor_);
      std::vector<const RunSpec*> specs(todo_.begin() + static_cast<std::ptrdiff_t>(cursor_),
                                        todo_.begin() + static_cast<std::ptrdiff_t>(cursor_ + n));
      cursor_ += n;
      claim(std::move(specs));
      continue;
    }
    if (waiting_.empty()) return std::nullopt;
    if (now - last_poll_ < kPoll) {
      if (!wait) return std::nullopt;
      lock.unlock();
      std::this_thread::sleep_for(kPoll / 5);
      lock.lock();
      continue;
    }
    last_poll_ = now;
    claim(std::exchange(waiting_, {}));
  }
}

bool RunSession::finished() const {
  std::lock_guard lock(mutex_);
  return ready_.empty() && cursor_ >= todo_.size() && waiting_.empty();
}

void RunSession::count(const std::string& status) {
  std::lock_guard lock(mutex_);
  if (status == "complete")
    ++summary_.complete;
  else if (status == "interrupted")
    ++summary_.interrupted;
  else
    ++summary_.failed;
}

RunSummary RunSession::summary() const {
  std::lock_guard lock(mutex_);
  return summary_;
}

RunSummary RunSession::close() {
  std::lock_guard lock(mutex_);
  if (!ready_.empty()) {
    std::vector<std::int64_t> ids;
    for (const auto& t : ready_) ids.push_back(t.run_id);
    writer_.release_runs(std::move(ids), "interrupted before it started");
    ready_.clear();
  }
  const std::size_t accounted =
      summary_.complete + summary_.failed + summary_.interrupted + summary_.elsewhere;
  summary_.interrupted += todo_.size() > accounted ? todo_.size() - accounted : 0;
  summary_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string status = summary_.interrupted ? "interrupted" : summary_.failed ? "failed" : "complete";
  writer_.finish_study(
      study_id_, status,
      summary_.failed ? fmt::format("{} of {} runs failed", summary_.failed, summary_.total) : "",
      summary_.wall_s);
  writer_.flush();
  summary_.lost = writer_.lost_runs();
  return summary_;
}

}  // namespace beamride::studies
