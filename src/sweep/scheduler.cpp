// Running a sweep (docs/sweep.md, "Parallelism"): the runs are cut into blocks; within a block
// the workers of the thread pool take runs one at a time from a shared counter, each MPI rank a
// contiguous share; while the pool computes block k, the main thread writes block k-1.
//   (SweepSpec, folder) => rows in run order => writer.hpp's SweepOutput
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <functional>
#include <optional>
#include <string>
#include <vector>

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

/// Makes and simulates the scenario of any run. Fast path: every axis a plain numeric key, so
/// the fields of one resolved base are set directly (NumericOverride) and the cross-key limits
/// checked; otherwise the base, parsed once, is resolved with the run's values as --set flags.
class RunMaker {
 public:
  RunMaker(const SweepSpec& spec, bool reparse)
      : spec_(spec), base_(spec.base, std::nullopt), base_scenario_(base_.resolve()) {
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
  };

  /// The result of run `index`: simulated, or refused by the scenario as invalid input.
  SimulationResult run(std::uint64_t index, Scratch& w) const {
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
        s = base_.resolve(w.sets);
      }
      r = simulate(s, nullptr, RunOptions{.output_clock = false});
    } catch (const InputError& e) {
      r.status = IntegrationStatus::invalid_input;
      r.failure_cause = "invalid: " + format_input_error(SourcePos{}, e.key(), e.problem(),
                                                         e.expected(), e.got(), e.hint());
    }
    return r;
  }

 private:
  const SweepSpec& spec_;
  ScenarioTemplate base_;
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
    std::uint64_t stop_now = kGoOn;
    for (std::uint64_t b0 = start_; b0 < total_ && stop_now == kGoOn;) {
      const std::uint64_t n = std::min(block_, total_ - b0);
      // this rank's contiguous share of the block
      const std::uint64_t lo = n * static_cast<std::uint64_t>(group_.rank()) / group_.size();
      const std::uint64_t hi = n * static_cast<std::uint64_t>(group_.rank() + 1) / group_.size();
      compute_block(b0, lo, hi, stop_now);
      // an interrupt during block k may have cut some of its runs: every rank drops the block
      std::string flags;  // any rank's interrupt cuts the block everywhere
      group_.gather(interrupt_signal() != 0 ? "1" : "0", flags);
      std::uint64_t cut = flags.find('1') != std::string::npos ? 1 : 0;
      group_.broadcast(cut);
      if (cut != 0) {
        if (stop_now == kGoOn) stop_now = kSignal;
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

  /// Runs written to the file when the loop stopped.
  std::uint64_t done() const { return done_; }

 private:
  /// One block's rows (this rank's share) and whether each is ok.
  struct Rows {
    explicit Rows(std::uint64_t n) : text(n), ok(n) {}
    std::vector<std::string> text;
    std::vector<char> ok;
  };

  /// Computes this rank's runs [lo, hi) of the block at b0 into cur_; meanwhile the main thread
  /// writes the pending block (its stop reason into stop_now) before it joins the work.
  void compute_block(std::uint64_t b0, std::uint64_t lo, std::uint64_t hi, std::uint64_t& stop_now) {
    std::atomic<std::uint64_t> next{lo};
    Rows& rows = cur_;
    const std::function<void(unsigned)> work = [&](unsigned) {
      RunMaker::Scratch scratch;
      for (;;) {
        const std::uint64_t k = next.fetch_add(1, std::memory_order_relaxed);
        if (k >= hi) return;
        const std::uint64_t index = b0 + k;
        const sweep_detail::ResultCells cells = sweep_detail::result_cells(maker_.run(index, scratch));
        rows.text[k] = spec_.run_cells(index) + "," + cells.text + "\n";
        rows.ok[k] = cells.ok ? 1 : 0;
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
    std::uint64_t mine_failed = 0;
    for (std::uint64_t k = pending_.lo; k < pending_.hi; ++k) {
      mine += prev_.text[k];
      mine_failed += prev_.ok[k] ? 0 : 1;
    }
    std::string all;
    group_.gather(mine, all);
    const std::uint64_t failed = group_.sum(mine_failed);
    std::uint64_t stop_now = interrupt_signal() != 0 ? kSignal : kGoOn;
    if (group_.rank() == 0) {
      rep_.failed += failed;
      if (!output_.append(all)) stop_now = kWriteFailed;
    }
    group_.broadcast(stop_now);
    done_ = pending_.b0 + pending_.n;
    pending_.has = false;
    if (group_.rank() == 0 && opt_.progress) {
      const auto now = Clock::now();
      const double el = std::chrono::duration<double>(now - t_start_).count();
      if (std::chrono::duration<double>(now - last_draw_).count() > 0.2 || done_ == total_) {
        draw_progress(done_, total_, el > 0 ? static_cast<double>(done_ - start_) / el : 0.0,
                      done_ == total_);
        last_draw_ = now;
      }
    }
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
  Clock::time_point last_draw_ = Clock::now();
  const std::uint64_t block_;
  Rows cur_, prev_;
  Pending pending_;
  ThreadPool pool_;
};

/// Rank 0 checks the folder and opens the output (or refuses); every rank learns where to start.
std::uint64_t open_output(const sweep_comm::Group& group, sweep_detail::SweepOutput& output,
                          const SweepSpec& spec, const SweepOptions& opt) {
  std::uint64_t start = 0;
  std::string refusal;
  if (group.rank() == 0) {
    try {
      start = output.open(spec, opt, spec.runs());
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
  const std::uint64_t start = open_output(group, output, spec, opt);
  rep.resumed_from = start;

  const RunMaker maker(spec, opt.reparse);
  // SIGINT / SIGTERM: recorded by the handler (interrupt.hpp), polled between blocks; a run caught
  // in the middle stops as `interrupted`, so the block it is in is not written (it is run again on
  // --resume) and no row is lost or repeated
  std::optional<InterruptScope> interrupts;
  if (opt.handle_signals) interrupts.emplace();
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
