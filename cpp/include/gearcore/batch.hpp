// Batch runs: many variants of a model simulated on a pool of worker threads, each
// variant reduced to a few numbers (reducers) before its signals are freed.
//
// Every variant is one independent simulate() call (its own CVODE instance and
// SUNContext) followed by its reducers, all on the worker that took it: a variant's
// result does not depend on the thread count or on which worker ran it, bit for bit.
// No Python here; the binding (cpp/bindings/bind_sweep.cpp) drives a Batch from the
// calling thread with the GIL released.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gearcore/model.hpp"
#include "gearcore/simulate.hpp"
#include "gearcore/solution.hpp"

namespace gearcore {

enum class ReducerKind {
    rms,                  // exact RMS of a DOF's acceleration over the window (the quadrature of
                          // Solution::acceleration_square_integral; the samples' RMS without it)
    scaled_rms,           // rms * scale (e.g. beta_rms = I4 R3/(T_d4 R4) * rms of the driving gear)
    peak,                 // max |acceleration| over the window's samples
    crest_factor,         // peak / RMS of the window's samples
    kurtosis,             // Pearson kurtosis of the window's samples (NaN for a constant signal)
    impacts,              // contact onsets (to_mode != 0) of an element inside the window with
                          // approach speed |delta'| > threshold
    impact_rate,          // impacts per second of window
    impact_energy_rate,   // scale * sum of the impacts' approach speed squared, per
                          // second (scale = m_eff / 2: approach kinetic energy, W)
    impact_impulse_rate,  // scale * sum of the impacts' approach speeds, per second
                          // (scale = m_eff: approach momentum per second, N or N m)
    free_flight_fraction,  // share of the window the element spends in mode 0, integrated
                           // exactly between its located events
};

// One number computed from a variant's Solution. `target` is a DOF name (rms, scaled_rms,
// peak, crest_factor, kurtosis) or an element name (impacts, impact_rate,
// impact_energy_rate, impact_impulse_rate, free_flight_fraction), resolved in each
// variant's model.
struct Reducer {
    ReducerKind kind = ReducerKind::rms;
    std::string target;
    // Window (t_from, t_to) in s; edges at the nearest output samples (sample_window,
    // window.hpp: the one window rule). whole_run: every sample.
    bool whole_run = true;
    double t_from = 0.0;
    double t_to = 0.0;
    double threshold = 0.0;  // impacts and their rates: minimum approach speed
    double scale = 1.0;      // scaled_rms, impact_energy_rate, impact_impulse_rate
};

// First and last sample of a reducer's window in `sol`; throws std::invalid_argument for
// a window outside the computed samples or holding fewer than two.
struct SampleRange {
    long first = 0;
    long last = 0;
};
SampleRange window_samples(const Solution& sol, const Reducer& reducer);

// The reducer's value for `sol`. Throws std::invalid_argument for an unknown
// target or a bad window.
double reduce(const Solution& sol, const Reducer& reducer);

// Status of a variant whose simulate() or reducers threw (an invalid option or target
// for this variant): flag name "INVALID", the exception's text in the message.
constexpr int kVariantError = -1005;

struct VariantResult {
    // Finished (successfully or not). False: not run, or interrupted while running.
    bool done = false;
    int status = 0;  // 0 ok; a CVODE flag, a gearcore code (simulate.hpp) or kVariantError
    std::string flag_name;
    std::string message;
    double t_reached = 0.0;
    SolverStats stats;
    double seconds = 0.0;                // wall time of the variant (simulate + reducers)
    std::vector<double> values;          // one per reducer; NaN unless the run succeeded
    std::unique_ptr<Solution> solution;  // when kept (BatchOptions::keep)
};

struct BatchOptions {
    int threads = 0;  // worker threads; 0: hardware concurrency; never more than variants
    // Per variant: keep its Solution in the result (size 0: none, 1: all or none, n).
    std::vector<char> keep;
    // Back-pressure for a consumer that takes kept solutions as they come
    // (Batch::take_solution): at most this many kept solutions not yet taken; a worker
    // waits before starting a variant to keep beyond it. 0: unlimited.
    std::size_t max_pending_solutions = 0;
};

// max_pending_solutions for a consumer taking each kept solution as it comes, on one
// thread (the Python sweep's callback): two per worker thread the batch will run, plus
// two, so no worker waits while the consumer keeps up.
std::size_t pending_solutions_for_consumer(int threads, std::size_t variants);

// A batch run in the background. Typical use: start(); loop next_finished() until it
// returns kAllReported, handling each finished variant; or cancel() to stop early.
// Results are read after a variant has been returned by next_finished, or after join().
class Batch {
public:
    static constexpr long kTimeout = -1;      // next_finished: nothing finished in time
    static constexpr long kAllReported = -2;  // next_finished: no variant is left to report

    // options: one for all variants or one per variant; reducers likewise (one list for
    // all, or one list per variant, each of the same length). Throws
    // std::invalid_argument for mismatched sizes.
    Batch(std::vector<Model> models, std::vector<SimulationOptions> options,
          std::vector<std::vector<Reducer>> reducers, BatchOptions batch_options);
    ~Batch();  // cancels and joins
    Batch(const Batch&) = delete;
    Batch& operator=(const Batch&) = delete;

    void start();
    // The index of a variant that finished since the last call (completion order), or
    // kTimeout after `timeout_s`, or kAllReported once the workers have stopped and every
    // finished variant has been returned.
    long next_finished(double timeout_s);
    // Move out a kept solution (nullptr if none), releasing its back-pressure slot.
    std::unique_ptr<Solution> take_solution(long variant);
    // Start no more variants; running ones are interrupted (they end not done).
    void cancel();
    bool cancelled() const { return cancel_.load(); }
    void join();

    std::size_t size() const { return models_.size(); }
    std::size_t num_reducers() const { return num_reducers_; }
    const VariantResult& result(std::size_t i) const { return results_[i]; }
    std::vector<VariantResult>& results() { return results_; }

private:
    void work();
    void run_variant(std::size_t i);
    bool keeps(std::size_t i) const;

    std::vector<Model> models_;
    std::vector<SimulationOptions> options_;
    std::vector<std::vector<Reducer>> reducers_;
    BatchOptions batch_;
    std::size_t num_reducers_ = 0;
    std::vector<VariantResult> results_;

    std::atomic<bool> cancel_{false};
    std::atomic<std::size_t> next_{0};
    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable finished_cv_;  // a variant finished or a worker stopped
    std::condition_variable slot_cv_;      // a kept solution was taken, or cancel
    std::deque<long> finished_;
    int active_workers_ = 0;
    std::size_t pending_solutions_ = 0;
    std::vector<char> slot_held_;  // variant i holds a back-pressure slot (under mutex_)
    bool started_ = false;
};

// Run every variant and return the results in variant order (blocking).
std::vector<VariantResult> run_batch(std::vector<Model> models, const SimulationOptions& options,
                                     const std::vector<Reducer>& reducers, int threads = 0,
                                     bool keep_signals = false);

}  // namespace gearcore
