// fsmh-sim — run_parallel(), shared by the sweep outputs (outputs.cpp, outputs_csv.cpp).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

namespace fsmh_sim {

/// Runs work(k) for k in [0, n) on up to `threads` threads (the calling one included); each k runs once.
template <typename Work>
void run_parallel(std::size_t n, std::int32_t threads, const Work& work) {
    const std::size_t n_threads = std::min<std::size_t>(n, static_cast<std::size_t>(std::max<std::int32_t>(threads, 1)));
    std::atomic<std::size_t> next{0};
    auto worker = [&]() {
        for (std::size_t k = next.fetch_add(1); k < n; k = next.fetch_add(1)) {
            work(k);
        }
    };
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < n_threads; ++t) {
        pool.emplace_back(worker);
    }
    worker();
    for (std::thread& t : pool) {
        t.join();
    }
}

}  // namespace fsmh_sim
