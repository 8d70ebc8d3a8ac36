// fsmh-sim — parallel sweeps (see sweep.hpp).
#include "fsmh_sim/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>

namespace fsmh_sim {

TransportFactory ideal_transport_factory() {
    return [](const SimConfig& config) -> std::unique_ptr<Transport> {
        return std::make_unique<IdealTransport>(config, 1U);
    };
}

SweepResult run_sweep(const SweepRequest& request) {
    SweepResult out;
    const std::size_t n_cases = request.cases.size();
    const std::size_t n_models = request.models.size();
    out.results.assign(n_models, std::vector<CaseResult>(n_cases));
    const std::size_t total = n_cases * n_models;
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> done{0};
    std::atomic<bool> failed{false};
    std::mutex error_mutex;
    const auto t0 = std::chrono::steady_clock::now();

    // Each worker owns one transport and keeps its slots busy: a slot that
    // finishes its case takes the next (model, case) job. Results land at the
    // job's index, so the output does not depend on the number of threads or slots.
    // The runners are reused from case to case (no heap work per case once their
    // buffers have grown to the longest case).
    auto worker = [&]() {
        std::unique_ptr<Transport> transport = request.transport(request.base);
        if (!transport) {
            std::lock_guard<std::mutex> lock(error_mutex);
            if (out.error.empty()) {
                out.error = "cannot create the transport";
            }
            failed.store(true);
            return;
        }
        const std::size_t n_slots = std::max<std::size_t>(1U, transport->slots());
        std::vector<CaseRunner> runners(n_slots);
        std::vector<std::size_t> job_of(n_slots, 0);
        std::vector<std::uint8_t> active(n_slots, 0U);
        std::vector<std::int32_t> ticks(n_slots, 0);
        std::vector<fsmh::Perception> in(n_slots);
        std::vector<fsmh::Command> cmds(n_slots);
        // Take the next job into slot k; a case without any control call finishes at once.
        auto load = [&](std::size_t k) {
            for (;;) {
                const std::size_t job = next.fetch_add(1);
                if (job >= total || failed.load()) {
                    active[k] = 0U;
                    return;
                }
                SimConfig config = request.base;
                config.model = request.models[job / n_cases];
                job_of[k] = job;
                runners[k].start(request.cases[job % n_cases], config, nullptr);
                if (!runners[k].done()) {
                    transport->begin_case(k, config.model);
                    active[k] = 1U;
                    return;
                }
                out.results[job / n_cases][job % n_cases] = runners[k].finish();
                done.fetch_add(1);
            }
        };
        for (std::size_t k = 0; k < n_slots; ++k) {
            load(k);
        }
        for (;;) {
            bool any = false;
            for (std::size_t k = 0; k < n_slots; ++k) {
                if (active[k] != 0U) {
                    in[k] = runners[k].perception();
                    ticks[k] = runners[k].tick();
                    any = true;
                }
            }
            if (!any) {
                break;
            }
            if (!transport->exchange(n_slots, active.data(), ticks.data(), in.data(), cmds.data())) {
                std::lock_guard<std::mutex> lock(error_mutex);
                if (out.error.empty()) {
                    out.error = transport->error();
                }
                failed.store(true);
                break;
            }
            for (std::size_t k = 0; k < n_slots; ++k) {
                if (active[k] == 0U) {
                    continue;
                }
                runners[k].apply(cmds[k]);
                if (request.base.fast_forward && runners[k].inert()) {
                    runners[k].fast_forward();
                }
                if (runners[k].done()) {
                    const std::size_t job = job_of[k];
                    out.results[job / n_cases][job % n_cases] = runners[k].finish();
                    done.fetch_add(1);
                    load(k);
                }
            }
        }
    };

    const std::int32_t n_threads = std::max<std::int32_t>(1, request.threads);
    std::vector<std::thread> pool;
    for (std::int32_t t = 1; t < n_threads; ++t) {
        pool.emplace_back(worker);
    }
    std::thread progress_thread;
    std::atomic<bool> finished{false};
    if (request.progress) {
        progress_thread = std::thread([&]() {
            bool printed = false;
            while (!finished.load()) {
                std::this_thread::sleep_for(std::chrono::milliseconds(200));
                const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                if (elapsed < 2.0 || finished.load()) {
                    continue;
                }
                const std::size_t d = done.load();
                std::fprintf(stderr, "\r[fsmh-sim] %zu/%zu runs (%.0f%%), %.1f s", d, total,
                             100.0 * static_cast<double>(d) / static_cast<double>(std::max<std::size_t>(total, 1)),
                             elapsed);
                printed = true;
            }
            if (printed) {
                std::fprintf(stderr, "\n");
            }
        });
    }
    worker();
    for (auto& t : pool) {
        t.join();
    }
    finished.store(true);
    if (progress_thread.joinable()) {
        progress_thread.join();
    }
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace fsmh_sim
