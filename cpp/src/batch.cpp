#include "gearcore/batch.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <utility>

#include "gearcore/moments.hpp"
#include "gearcore/rattle.hpp"
#include "gearcore/window.hpp"
#include "parallel.hpp"
#include "validate.hpp"

namespace gearcore {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool reads_dof(ReducerKind k) {
    return k == ReducerKind::rms || k == ReducerKind::scaled_rms || k == ReducerKind::peak ||
           k == ReducerKind::crest_factor || k == ReducerKind::kurtosis;
}

const char* kind_name(ReducerKind k) {
    switch (k) {
        case ReducerKind::rms:
            return "rms";
        case ReducerKind::scaled_rms:
            return "scaled_rms";
        case ReducerKind::peak:
            return "peak";
        case ReducerKind::crest_factor:
            return "crest_factor";
        case ReducerKind::kurtosis:
            return "kurtosis";
        case ReducerKind::impacts:
            return "impacts";
        case ReducerKind::impact_rate:
            return "impact_rate";
        case ReducerKind::impact_energy_rate:
            return "impact_energy_rate";
        case ReducerKind::impact_impulse_rate:
            return "impact_impulse_rate";
        case ReducerKind::free_flight_fraction:
            return "free_flight_fraction";
    }
    return "?";
}

// Index of `name` in `names`, or -1.
long find(const std::vector<std::string>& names, const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? -1L : static_cast<long>(it - names.begin());
}

// Contact onsets and free flight of element `e` between samples first..last, from the
// solution's events (contact_summary, rattle.hpp: the one rule for every caller).
ContactSummary contacts(const Solution& sol, long e, const SampleRange& r, double threshold) {
    const std::size_t n = sol.events.size();
    std::vector<double> t(n), rate(n);
    std::vector<int> element(n), to_mode(n);
    for (std::size_t i = 0; i < n; ++i) {
        t[i] = sol.events[i].t;
        rate[i] = sol.events[i].rate;
        element[i] = sol.events[i].element;
        to_mode[i] = sol.events[i].to_mode;
    }
    const int mode = sol.mode[static_cast<std::size_t>(e * sol.capacity + r.first)];
    return contact_summary(t.data(), element.data(), to_mode.data(), rate.data(),
                           static_cast<long>(n), static_cast<int>(e), mode,
                           sol.t[static_cast<std::size_t>(r.first)],
                           sol.t[static_cast<std::size_t>(r.last)], threshold);
}

}  // namespace

std::size_t pending_solutions_for_consumer(int threads, std::size_t variants) {
    return 2 * static_cast<std::size_t>(
                   resolve_threads(threads, static_cast<std::int64_t>(variants))) +
           2;
}

SampleRange window_samples(const Solution& sol, const Reducer& reducer) {
    const long n = sol.filled;
    if (n < 2)
        invalid("reducer " + std::string(kind_name(reducer.kind)) + "(" + reducer.target +
                "): the solution has fewer than two samples");
    if (reducer.whole_run) return {0, n - 1};
    const double* t = sol.t.data();
    const SampleWindow w =
        sample_window([t](long i) { return t[i]; }, n, reducer.t_from, reducer.t_to);
    const std::string window = "reducer window (" + format_value(reducer.t_from) + ", " +
                               format_value(reducer.t_to) + ") s";
    if (w.status == WindowStatus::outside)
        invalid(window + " must be increasing and inside the computed samples [" +
                format_value(t[0]) + ", " + format_value(t[n - 1]) + "] s");
    if (w.status == WindowStatus::too_few) invalid(window + " holds fewer than two samples");
    return {w.first, w.last};
}

double reduce(const Solution& sol, const Reducer& reducer) {
    const SampleRange r = window_samples(sol, reducer);
    const auto cap = static_cast<std::size_t>(sol.capacity);
    if (reads_dof(reducer.kind)) {
        const long d = find(sol.dof_names, reducer.target);
        if (d < 0)
            invalid(std::string(kind_name(reducer.kind)) + ": unknown DOF '" + reducer.target +
                    "'");
        const std::size_t row = static_cast<std::size_t>(d) * cap;
        const auto first = static_cast<std::size_t>(r.first);
        if ((reducer.kind == ReducerKind::rms || reducer.kind == ReducerKind::scaled_rms) &&
            sol.exact_rms) {
            const double value = exact_rms(sol, static_cast<int>(d), r.first, r.last);
            return reducer.kind == ReducerKind::scaled_rms ? reducer.scale * value : value;
        }
        const signal::Moments m =
            signal::reduce(sol.acceleration.data() + row + first, r.last - r.first + 1, 1, false);
        switch (reducer.kind) {
            case ReducerKind::rms:
                return signal::rms(m);
            case ReducerKind::scaled_rms:
                return reducer.scale * signal::rms(m);
            case ReducerKind::peak:
                return signal::peak(m);
            case ReducerKind::crest_factor:
                return signal::crest_factor(m);
            default:
                return signal::kurtosis(m);
        }
    }
    const long e = find(sol.element_names, reducer.target);
    if (e < 0)
        invalid(std::string(kind_name(reducer.kind)) + ": unknown element '" + reducer.target +
                "'");
    const ContactSummary c = contacts(sol, e, r, reducer.threshold);
    switch (reducer.kind) {
        case ReducerKind::impacts:
            return static_cast<double>(c.impacts);
        case ReducerKind::impact_rate:
            return static_cast<double>(c.impacts) / c.span;
        case ReducerKind::impact_energy_rate:
            return reducer.scale * c.approach_speed_square_sum / c.span;
        case ReducerKind::impact_impulse_rate:
            return reducer.scale * c.approach_speed_sum / c.span;
        default:
            return c.free_time / c.span;
    }
}

Batch::Batch(std::vector<Model> models, std::vector<SimulationOptions> options,
             std::vector<std::vector<Reducer>> reducers, BatchOptions batch_options)
    : models_(std::move(models)), options_(std::move(options)), reducers_(std::move(reducers)),
      batch_(std::move(batch_options)) {
    const std::size_t n = models_.size();
    auto one_or_n = [n](std::size_t size) { return size == 1 || (size == n && n > 0); };
    if (!one_or_n(options_.size()))
        invalid("batch: options must hold one entry or one per variant (" + std::to_string(n) +
                "), got " + std::to_string(options_.size()));
    if (reducers_.empty()) reducers_.emplace_back();
    if (!one_or_n(reducers_.size()))
        invalid("batch: reducers must hold one list or one per variant (" + std::to_string(n) +
                "), got " + std::to_string(reducers_.size()));
    num_reducers_ = reducers_.front().size();
    for (const auto& list : reducers_) {
        if (list.size() != num_reducers_)
            invalid("batch: every variant needs the same number of reducers (" +
                    std::to_string(num_reducers_) + "), got " + std::to_string(list.size()));
        for (const Reducer& r : list) {
            if (!r.whole_run &&
                !(std::isfinite(r.t_from) && std::isfinite(r.t_to) && r.t_from < r.t_to))
                invalid("reducer " + std::string(kind_name(r.kind)) + "(" + r.target +
                        "): window (" + format_value(r.t_from) + ", " + format_value(r.t_to) +
                        ") s must be increasing and finite");
            if (!(r.threshold >= 0.0))
                invalid("reducer " + std::string(kind_name(r.kind)) + "(" + r.target +
                        "): threshold must be non-negative, got " + format_value(r.threshold));
        }
    }
    if (!(batch_.keep.size() <= 1 || batch_.keep.size() == n))
        invalid("batch: keep must hold 0, 1 or one entry per variant (" + std::to_string(n) +
                "), got " + std::to_string(batch_.keep.size()));
    results_.resize(n);
    for (VariantResult& r : results_) r.values.assign(num_reducers_, kNaN);  // also if never run
    slot_held_.assign(n, 0);
}

Batch::~Batch() {
    cancel();
    join();
}

bool Batch::keeps(std::size_t i) const {
    if (batch_.keep.empty()) return false;
    return batch_.keep.size() == 1 ? batch_.keep[0] != 0 : batch_.keep[i] != 0;
}

void Batch::start() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (started_) return;
    started_ = true;
    const int threads = resolve_threads(batch_.threads, static_cast<std::int64_t>(models_.size()));
    if (models_.empty()) return;
    active_workers_ = threads;
    workers_.reserve(static_cast<std::size_t>(threads));
    for (int w = 0; w < threads; ++w) workers_.emplace_back([this] { work(); });
}

void Batch::work() {
    for (;;) {
        if (cancel_.load()) break;
        const std::size_t i = next_.fetch_add(1);
        if (i >= models_.size()) break;
        if (keeps(i) && batch_.max_pending_solutions > 0) {
            std::unique_lock<std::mutex> lock(mutex_);
            slot_cv_.wait(lock, [&] {
                return cancel_.load() || pending_solutions_ < batch_.max_pending_solutions;
            });
            if (cancel_.load()) break;
            ++pending_solutions_;
            slot_held_[i] = 1;
        }
        run_variant(i);
        std::lock_guard<std::mutex> lock(mutex_);
        if (results_[i].done) {
            finished_.push_back(static_cast<long>(i));
        } else if (slot_held_[i]) {
            slot_held_[i] = 0;  // interrupted: nothing to take
            --pending_solutions_;
        }
        finished_cv_.notify_all();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    --active_workers_;
    finished_cv_.notify_all();
}

void Batch::run_variant(std::size_t i) {
    VariantResult& out = results_[i];
    const auto start = std::chrono::steady_clock::now();
    SimulationOptions opt = options_[options_.size() == 1 ? 0 : i];
    // A running simulation polls the batch's cancel flag (and the caller's own poll).
    std::function<bool(double)> outer = std::move(opt.interrupted);
    opt.interrupted = [this, &outer](double t) { return cancel_.load() || (outer && outer(t)); };
    const std::vector<Reducer>& reducers = reducers_[reducers_.size() == 1 ? 0 : i];
    out.values.assign(num_reducers_, kNaN);
    try {
        Solution sol = simulate(models_[i], opt);
        if (sol.status == kInterrupted) return;  // not done
        out.status = sol.status;
        out.flag_name = sol.flag_name;
        out.message = sol.message;
        out.t_reached = sol.t_reached;
        out.stats = sol.stats;
        if (sol.ok()) {
            for (std::size_t j = 0; j < reducers.size(); ++j)
                out.values[j] = reduce(sol, reducers[j]);
        }
        if (keeps(i)) out.solution = std::make_unique<Solution>(std::move(sol));
    } catch (const std::exception& e) {
        out.status = kVariantError;
        out.flag_name = "INVALID";
        out.message = e.what();
        out.values.assign(num_reducers_, kNaN);
        out.solution.reset();
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.done = true;
}

long Batch::next_finished(double timeout_s) {
    std::unique_lock<std::mutex> lock(mutex_);
    auto ready = [&] { return !finished_.empty() || active_workers_ == 0; };
    if (!ready()) {
        const auto wait = std::chrono::duration<double>(std::max(timeout_s, 0.0));
        if (!finished_cv_.wait_for(lock, wait, ready)) return kTimeout;
    }
    if (finished_.empty()) return kAllReported;
    const long i = finished_.front();
    finished_.pop_front();
    return i;
}

std::unique_ptr<Solution> Batch::take_solution(long variant) {
    std::unique_ptr<Solution> out;
    std::lock_guard<std::mutex> lock(mutex_);
    if (variant < 0 || static_cast<std::size_t>(variant) >= results_.size()) return out;
    const auto i = static_cast<std::size_t>(variant);
    out = std::move(results_[i].solution);
    if (slot_held_[i]) {
        slot_held_[i] = 0;
        --pending_solutions_;
        slot_cv_.notify_all();
    }
    return out;
}

void Batch::cancel() {
    cancel_.store(true);
    std::lock_guard<std::mutex> lock(mutex_);
    slot_cv_.notify_all();
}

void Batch::join() {
    for (auto& w : workers_)
        if (w.joinable()) w.join();
    workers_.clear();
}

std::vector<VariantResult> run_batch(std::vector<Model> models, const SimulationOptions& options,
                                     const std::vector<Reducer>& reducers, int threads,
                                     bool keep_signals) {
    BatchOptions bo;
    bo.threads = threads;
    bo.keep = {static_cast<char>(keep_signals)};
    Batch batch(std::move(models), {options}, {reducers}, std::move(bo));
    batch.start();
    batch.join();
    return std::move(batch.results());
}

}  // namespace gearcore
