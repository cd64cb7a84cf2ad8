// A minimal parallel loop on std::thread: tasks 0..n-1 handed out through an atomic
// counter; the first exception thrown by a task is rethrown on the calling thread.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace gearcore {

// Threads to use for `requested` (0 = all hardware threads), never more than tasks.
inline int resolve_threads(int requested, std::int64_t tasks) {
    // hardware_concurrency() reads /sys on Linux: a few microseconds, so ask once.
    static const int hardware = static_cast<int>(std::thread::hardware_concurrency());
    int n = requested > 0 ? requested : hardware;
    n = std::max(n, 1);
    return static_cast<int>(std::min<std::int64_t>(n, std::max<std::int64_t>(tasks, 1)));
}

template <class Task>
void parallel_for(std::int64_t tasks, int threads, Task&& task) {
    threads = resolve_threads(threads, tasks);
    if (threads <= 1) {
        for (std::int64_t i = 0; i < tasks; ++i) task(i);
        return;
    }
    std::atomic<std::int64_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto worker = [&] {
        for (;;) {
            const std::int64_t i = next.fetch_add(1);
            if (i >= tasks) return;
            try {
                task(i);
            } catch (...) {
                std::lock_guard<std::mutex> lock(error_mutex);
                if (!error) error = std::current_exception();
                next.store(tasks);  // stop handing out work
            }
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads - 1));
    for (int w = 1; w < threads; ++w) pool.emplace_back(worker);
    worker();
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace gearcore
