// Running a sweep (docs/sweep.md, "Parallelism"): the runs are cut into blocks; within a block
// the workers of the thread pool take runs one at a time from a shared counter, each MPI rank a
// contiguous share; while the pool computes block k, the main thread writes block k-1.
//   (SweepSpec, folder) => rows in run order => writer.hpp's SweepOutput
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "ddmr/base/interrupt.hpp"
#include "ddmr/base/thread_pool.hpp"
#include "ddmr/sweep/sweep.hpp"
#include "sweep_comm.hpp"
#include "writer.hpp"

namespace ddmr {
namespace fs = std::filesystem;

bool sweep_under_mpi() { return sweep_comm::launched_with_mpi(); }

namespace {

using Clock = std::chrono::steady_clock;

void draw_progress(std::uint64_t done, std::uint64_t total, double rate, bool final) {
  const double frac = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  constexpr int kWidth = 30;
  const int fill = static_cast<int>(frac * kWidth);
  const double left = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
  const long secs = static_cast<long>(left + 0.5);
  std::fprintf(stderr, "\r[%-*s] %5.1f%% %llu/%llu runs  %.3g runs/s  %ld:%02ld:%02ld left%s",
               kWidth, std::string(static_cast<std::size_t>(fill), '=').c_str(), 100.0 * frac,
               static_cast<unsigned long long>(done), static_cast<unsigned long long>(total), rate,
               secs / 3600, (secs / 60) % 60, secs % 60, final ? "\n" : "");
  std::fflush(stderr);
}

/// Redraws the progress bar from its own thread at least once a second, however long a block
/// takes: the runs done are read from a counter the workers bump after each run.
class ProgressTicker {
 public:
  /// Draws `shown()` (runs done so far) of `total` every kPeriod, rates from the runs after
  /// `start` since `t_start`.
  ProgressTicker(std::function<std::uint64_t()> shown, std::uint64_t start, std::uint64_t total,
                 Clock::time_point t_start)
      : shown_(std::move(shown)), start_(start), total_(total), t_start_(t_start),
        thread_([this] { loop(); }) {}
  ~ProgressTicker() { stop(); }
  ProgressTicker(const ProgressTicker&) = delete;
  ProgressTicker& operator=(const ProgressTicker&) = delete;

  /// Stops the thread; then draws `done` as the final state when `final`.
  void stop(std::uint64_t done = 0, bool final = false) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (stopped_) return;
      stopped_ = true;
    }
    wake_.notify_all();
    thread_.join();
    if (final) draw(done, true);
  }

  /// Redraw period: twice a second, so that a slow terminal still sees one update a second.
  static constexpr std::chrono::milliseconds kPeriod{500};

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!wake_.wait_for(lock, kPeriod, [this] { return stopped_; })) {
      lock.unlock();
      draw(std::min(shown_(), total_), false);
      lock.lock();
    }
  }
  void draw(std::uint64_t done, bool final) const {
    const double el = std::chrono::duration<double>(Clock::now() - t_start_).count();
    draw_progress(done, total_, el > 0 ? static_cast<double>(done - std::min(done, start_)) / el : 0.0,
                  final);
  }

  std::function<std::uint64_t()> shown_;
  const std::uint64_t start_, total_;
  const Clock::time_point t_start_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopped_ = false;
  std::thread thread_;  // last: started once every other member is ready
};

/// Makes and simulates the scenario of any run. Fast path: every axis a plain numeric key, so
/// the fields of one resolved base are set directly (NumericOverride) and the cross-key limits
/// checked; otherwise the base, parsed once, is resolved with the run's values as --set flags.
/// A mission sweep resolves the base mission with the run's values and runs it whole.
class RunMaker {
 public:
  RunMaker(const SweepSpec& spec, bool reparse) : spec_(spec) {
    if (spec.mission) {
      mission_.emplace(*spec.mission, spec.base_sets);
      return;
    }
    base_.emplace(spec.base, spec.preset, spec.base_sets);
    base_scenario_ = base_->resolve();
    for (const SweepAxis& a : spec.axes) {
      const auto f = NumericOverride::find(a.key);
      bool numeric = f.has_value();
      if (numeric && a.kind == SweepAxis::Kind::list) {
        for (const std::string& v : a.list) numeric = numeric && !v.empty() && v.front() != '"';
      }
      if (!numeric || reparse) {
        fields_.clear();
        break;
      }
      fields_.push_back(*f);
    }
    fast_ = fields_.size() == spec.axes.size();
  }

  /// A worker's buffers, reused from run to run.
  struct Scratch {
    std::vector<std::string> sets;
    std::vector<double> values;
    std::optional<Scenario> scenario;
    sweep_detail::MissionTotals mission;  ///< a mission run's own totals
  };

  /// Whether each run is a mission (its row has the mission columns).
  bool is_mission() const { return mission_.has_value(); }

  /// The result of run `index`: simulated, or refused by the scenario as invalid input. For a
  /// mission, its legs summed (and its own totals in w.mission).
  SimulationResult run(std::uint64_t index, Scratch& w) const {
    if (mission_) return run_mission_index(index, w);
    if (!w.scenario) w.scenario = base_scenario_;
    Scenario& s = *w.scenario;
    SimulationResult r;
    try {
      if (fast_) {
        spec_.run_values(index, w.values);
        s = base_scenario_;
        for (std::size_t i = 0; i < fields_.size(); ++i) fields_[i].apply(s, w.values[i]);
        check_scenario_limits(s);
      } else {
        spec_.run_sets(index, w.sets);
        s = base_->resolve(w.sets);
      }
      // a motion run keeps the output clock: the tracking error is measured at its samples, as
      // `ddmr simulate` measures it (summary only, it would see t = 0 and the end alone); the
      // clock does not change the steps, so every other number is the same
      r = simulate(s, nullptr, RunOptions{.output_clock = s.motion.has_value()});
    } catch (const InputError& e) {
      r = invalid(e);
    }
    return r;
  }

 private:
  static SimulationResult invalid(const InputError& e) {
    SimulationResult r;
    r.status = IntegrationStatus::invalid_input;
    r.failure_cause = "invalid: " + format_input_error(SourcePos{}, e.key(), e.problem(),
                                                       e.expected(), e.got(), e.hint());
    return r;
  }

  SimulationResult run_mission_index(std::uint64_t index, Scratch& w) const {
    w.mission = {};
    try {
      spec_.run_sets(index, w.sets);
      const MissionSpec m = mission_->resolve(w.sets);
      const MissionResult res = run_mission(m);
      w.mission = sweep_detail::mission_totals(res);
      return sweep_detail::mission_result_totals(m, res);
    } catch (const InputError& e) {
      return invalid(e);
    }
  }

  const SweepSpec& spec_;
  std::optional<ScenarioTemplate> base_;
  std::optional<MissionTemplate> mission_;
  Scenario base_scenario_;
  std::vector<NumericOverride> fields_;
  bool fast_ = false;
};

/// Why the block loop stopped.
enum Stop : std::uint64_t { kGoOn = 0, kSignal = 1, kWriteFailed = 2 };

/// The blocks of one sweep session, from run `start` to the end or a stop. Two row buffers:
/// while the pool computes block k into one, the main thread first writes block k-1 from the
/// other (gathered from every rank), then joins the work. Every rank runs the same sequence of
/// collective calls, so MPI and single-process runs write the same file.
class BlockLoop {
 public:
  BlockLoop(const SweepSpec& spec, const RunMaker& maker, const sweep_comm::Group& group,
            sweep_detail::SweepOutput& output, const SweepOptions& opt, SweepReport& rep,
            std::uint64_t start, Clock::time_point t_start)
      : spec_(spec), maker_(maker), group_(group), output_(output), opt_(opt), rep_(rep),
        total_(spec.runs()), start_(start), done_(start), t_start_(t_start),
        block_(opt.block > 0 ? opt.block : std::uint64_t{2048} * rep.threads * group.size()),
        cur_(block_), prev_(block_), pool_(rep.threads) {}

  /// Runs every block; returns why it stopped (kGoOn: every run is written).
  std::uint64_t run() {
    std::optional<ProgressTicker> ticker;
    if (group_.rank() == 0 && opt_.progress) {
      // this rank's share times the ranks: exact without MPI, close with it (equal shares)
      const std::uint64_t ranks = static_cast<std::uint64_t>(group_.size());
      ticker.emplace([this, ranks] { return start_ + computed_.load(std::memory_order_relaxed) * ranks; },
                     start_, total_, t_start_);
    }
    const std::uint64_t stop_now = run_blocks();
    if (ticker) ticker->stop(done_, done_ == total_);
    return stop_now;
  }

  /// Runs written to the file when the loop stopped.
  std::uint64_t done() const { return done_; }

 private:
  std::uint64_t run_blocks() {
    std::uint64_t stop_now = kGoOn;
    for (std::uint64_t b0 = start_; b0 < total_ && stop_now == kGoOn;) {
      const std::uint64_t n = std::min(block_, total_ - b0);
      // this rank's contiguous share of the block
      const std::uint64_t lo = n * static_cast<std::uint64_t>(group_.rank()) / group_.size();
      const std::uint64_t hi = n * static_cast<std::uint64_t>(group_.rank() + 1) / group_.size();
      compute_block(b0, lo, hi, stop_now);
      // an interrupt during block k may have cut some of its runs: every rank keeps the finished
      // runs of the block up to the first one that is not, and the loop stops
      std::string flags;  // any rank's interrupt cuts the block everywhere
      group_.gather(interrupt_signal() != 0 ? "1" : "0", flags);
      std::uint64_t cut = flags.find('1') != std::string::npos ? 1 : 0;
      group_.broadcast(cut);
      if (cut != 0) {
        if (stop_now == kGoOn) stop_now = kSignal;
        // (block k-1 was written as block k started: compute_block flushes it first)
        if (flush_finished_prefix(b0, lo, hi) == kWriteFailed) stop_now = kWriteFailed;
        break;
      }
      pending_ = Pending{true, b0, n, lo, hi};
      std::swap(cur_, prev_);
      b0 += n;
    }
    if (pending_.has) {
      const std::uint64_t last = flush_pending();
      if (stop_now == kGoOn) stop_now = last;
    }
    // the signal came as the last block was written
    if (stop_now == kSignal && done_ == total_) stop_now = kGoOn;
    return stop_now;
  }

  /// One block's rows (this rank's share) and the status of each.
  struct Rows {
    explicit Rows(std::uint64_t n) : text(n), status(n) {}
    std::vector<std::string> text;
    std::vector<char> status;  ///< kRowOk, kRowFailed, kRowSaturated, or not written
  };
  static constexpr char kRowOk = '0', kRowFailed = '1', kRowSaturated = '2';
  /// Not finished: not computed yet, or stopped by the interrupt (its row is not written).
  static constexpr char kRowPending = 'p', kRowInterrupted = 'i';
  static bool finished(char status) { return status == kRowOk || status == kRowFailed || status == kRowSaturated; }

  /// After an interrupt in the block at b0: writes its finished rows up to the first unfinished
  /// one (over every rank: rank r's rows count only if the ranks before it finished their whole
  /// share), so that --resume continues right after them. Returns kGoOn or kWriteFailed.
  std::uint64_t flush_finished_prefix(std::uint64_t b0, std::uint64_t lo, std::uint64_t hi) {
    std::string mine, mine_status;
    for (std::uint64_t k = lo; k < hi && finished(cur_.status[k]); ++k) {
      mine += cur_.text[k];
      mine_status += cur_.status[k];
    }
    std::string all, statuses, shares;
    group_.gather(mine, all);
    group_.gather(mine_status, statuses);
    group_.gather(fmt::format("{} {}\n", mine_status.size(), hi - lo), shares);
    std::uint64_t kept = 0, stop_now = kGoOn;
    if (group_.rank() == 0) {
      // every rank's prefix in rank order: keep them while each share was finished whole
      std::size_t at = 0;
      for (int r = 0; r < group_.size(); ++r) {
        const std::size_t nl = shares.find('\n', at);
        unsigned long long p = 0, n = 0;
        std::sscanf(shares.c_str() + at, "%llu %llu", &p, &n);
        at = nl + 1;
        kept += p;
        if (p < n) break;
      }
      std::size_t end = 0;  // the end of the first `kept` rows (a row is one line)
      for (std::uint64_t i = 0; i < kept; ++i) end = all.find('\n', end) + 1;
      for (std::uint64_t i = 0; i < kept; ++i) {
        rep_.failed += statuses[i] == kRowFailed ? 1 : 0;
        rep_.saturated += statuses[i] == kRowSaturated ? 1 : 0;
      }
      if (!output_.append(all.substr(0, end))) stop_now = kWriteFailed;
    }
    group_.broadcast(kept);
    group_.broadcast(stop_now);
    done_ = b0 + kept;
    return stop_now;
  }

  /// Computes this rank's runs [lo, hi) of the block at b0 into cur_; meanwhile the main thread
  /// writes the pending block (its stop reason into stop_now) before it joins the work.
  void compute_block(std::uint64_t b0, std::uint64_t lo, std::uint64_t hi, std::uint64_t& stop_now) {
    std::atomic<std::uint64_t> next{lo};
    Rows& rows = cur_;
    std::fill(rows.status.begin() + static_cast<std::ptrdiff_t>(lo),
              rows.status.begin() + static_cast<std::ptrdiff_t>(hi), kRowPending);
    const std::function<void(unsigned)> work = [&](unsigned) {
      RunMaker::Scratch scratch;
      // after an interrupt no new run starts: the finished ones are written, the rest wait for
      // --resume
      while (interrupt_signal() == 0) {
        const std::uint64_t k = next.fetch_add(1, std::memory_order_relaxed);
        if (k >= hi) return;
        const std::uint64_t index = b0 + k;
        const SimulationResult r = maker_.run(index, scratch);
        if (r.status == IntegrationStatus::interrupted) {
          rows.status[k] = kRowInterrupted;  // cut in the middle: run again on --resume
          continue;
        }
        const sweep_detail::ResultCells cells =
            sweep_detail::result_cells(r, maker_.is_mission() ? &scratch.mission : nullptr);
        rows.text[k] = spec_.run_cells(index) + "," + cells.text + "\n";
        rows.status[k] = !cells.ok ? kRowFailed : cells.saturated ? kRowSaturated : kRowOk;
        computed_.fetch_add(1, std::memory_order_relaxed);
      }
    };
    pool_.start(work);
    std::exception_ptr error;
    try {
      if (pending_.has) stop_now = flush_pending();  // block k-1, while the pool computes block k
      work(0);
    } catch (...) {
      error = std::current_exception();
    }
    pool_.wait();  // the workers use this frame: wait for them before any exception leaves it
    if (error) std::rethrow_exception(error);
  }

  /// Writes the pending block; returns kGoOn, kSignal or kWriteFailed.
  std::uint64_t flush_pending() {
    std::string mine;
    std::uint64_t mine_failed = 0, mine_saturated = 0;
    for (std::uint64_t k = pending_.lo; k < pending_.hi; ++k) {
      mine += prev_.text[k];
      mine_failed += prev_.status[k] == kRowFailed ? 1 : 0;
      mine_saturated += prev_.status[k] == kRowSaturated ? 1 : 0;
    }
    std::string all;
    group_.gather(mine, all);
    const std::uint64_t failed = group_.sum(mine_failed);
    const std::uint64_t saturated = group_.sum(mine_saturated);
    std::uint64_t stop_now = interrupt_signal() != 0 ? kSignal : kGoOn;
    if (group_.rank() == 0) {
      rep_.failed += failed;
      rep_.saturated += saturated;
      if (!output_.append(all)) stop_now = kWriteFailed;
    }
    group_.broadcast(stop_now);
    done_ = pending_.b0 + pending_.n;
    pending_.has = false;
    return stop_now;
  }

  /// A computed block not yet written: its first run, size and this rank's share.
  struct Pending {
    bool has = false;
    std::uint64_t b0 = 0, n = 0, lo = 0, hi = 0;
  };

  const SweepSpec& spec_;
  const RunMaker& maker_;
  const sweep_comm::Group& group_;
  sweep_detail::SweepOutput& output_;
  const SweepOptions& opt_;
  SweepReport& rep_;
  const std::uint64_t total_, start_;
  std::uint64_t done_;
  const Clock::time_point t_start_;
  std::atomic<std::uint64_t> computed_{0};  ///< runs this rank finished in this session
  const std::uint64_t block_;
  Rows cur_, prev_;
  Pending pending_;
  ThreadPool pool_;
};

/// The wall time runs [start, total) should take on `workers` workers: the mean time of up to
/// kSamples runs spread evenly over them (a sweep's runs can differ in cost along an axis), timed
/// one after another on this thread, sampling for at most kSampleBudget (at least one run).
double estimate_seconds(const RunMaker& maker, std::uint64_t start, std::uint64_t total,
                        std::uint64_t workers) {
  constexpr std::uint64_t kSamples = 16;
  constexpr double kSampleBudget_s = 0.5;
  const std::uint64_t remaining = total - start;
  const std::uint64_t k = std::min(kSamples, remaining);
  RunMaker::Scratch scratch;
  const auto t0 = Clock::now();
  double elapsed = 0.0;
  std::uint64_t timed = 0;
  while (timed < k && (timed == 0 || elapsed < kSampleBudget_s)) {
    // the middle of the timed-th of k equal parts of the remaining runs
    const std::uint64_t index = start + (2 * timed + 1) * remaining / (2 * k);
    (void)maker.run(index, scratch);
    ++timed;
    elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  return elapsed / static_cast<double>(timed) * static_cast<double>(remaining) /
         static_cast<double>(std::max<std::uint64_t>(workers, 1));
}

/// A duration for a message: seconds, minutes or hours, three digits.
std::string duration_text(double s) {
  if (s < 120.0) return fmt::format("{:.3g} s", s);
  if (s < 3600.0) return fmt::format("{:.3g} min", s / 60.0);
  return fmt::format("{:.3g} h", s / 3600.0);
}

/// Rank 0 checks the folder, estimates a new sweep's time when there is a limit (refusing one
/// over it), and opens the output (or refuses); every rank learns where to start.
std::uint64_t open_output(const sweep_comm::Group& group, sweep_detail::SweepOutput& output,
                          const SweepSpec& spec, const SweepOptions& opt, const RunMaker& maker,
                          unsigned threads, SweepReport& rep) {
  std::uint64_t start = 0;
  std::string refusal;
  if (group.rank() == 0) {
    try {
      const std::uint64_t total = spec.runs();
      start = output.check(spec, opt, total);
      // a resumed sweep was accepted when it started: only a new one is estimated
      if (opt.max_estimated_s > 0.0 && start == 0 && total > 0) {
        const std::uint64_t workers = std::uint64_t{threads} * static_cast<std::uint64_t>(group.size());
        rep.estimated_s = estimate_seconds(maker, 0, total, workers);
        if (rep.estimated_s > opt.max_estimated_s) {
          throw InputError(
              SourcePos{spec.source}, "",
              fmt::format("the sweep is estimated at {} ({} runs on {} worker{}, from timed sample runs)",
                          duration_text(rep.estimated_s), total, workers, workers == 1 ? "" : "s"),
              "at most " + duration_text(opt.max_estimated_s) + " without --force",
              duration_text(rep.estimated_s), "use --force to run it anyway, or fewer or shorter runs");
        }
      }
      output.create(spec, start, total);
    } catch (const InputError& e) {
      refusal = e.what();
    }
  }
  group.broadcast(refusal);
  if (!refusal.empty()) throw InputError(SourcePos{}, "", refusal);
  group.broadcast(start);
  return start;
}

}  // namespace

SweepReport run_sweep(const SweepSpec& spec, const fs::path& dir, const SweepOptions& opt) {
  const auto t_start = Clock::now();
  sweep_comm::Group group;
  SweepReport rep;
  rep.processes = group.size();
  rep.threads = opt.threads == 0 ? default_thread_count() : opt.threads;
  sweep_detail::SweepOutput output(dir);
  const RunMaker maker(spec, opt.reparse);
  // SIGINT / SIGTERM: recorded by the handler (interrupt.hpp); no run starts after it, a run
  // caught in the middle stops as `interrupted` and is not written, and the finished runs of the
  // block up to the first unfinished one are written, so that --resume continues right after
  // them: no row is lost or repeated
  std::optional<InterruptScope> interrupts;
  if (opt.handle_signals) interrupts.emplace();
  const std::uint64_t start = open_output(group, output, spec, opt, maker, rep.threads, rep);
  rep.resumed_from = start;

  BlockLoop loop(spec, maker, group, output, opt, rep, start, t_start);
  const std::uint64_t stop_now = loop.run();
  if (stop_now != kGoOn) {
    rep.interrupted = stop_now == kSignal;
    rep.signal = rep.interrupted ? interrupt_signal() : 0;
  }
  rep.runs = loop.done();
  if (group.rank() == 0) output.finish(loop.done() == spec.runs());
  if (opt.progress && group.rank() == 0 && rep.interrupted) std::fputc('\n', stderr);
  rep.seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
  return rep;
}

}  // namespace ddmr
