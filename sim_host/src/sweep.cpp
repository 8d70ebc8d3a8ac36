// fsmh-sim — parallel sweeps (see sweep.hpp).
#include "fsmh_sim/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>

#include "fsmh_sim/known_command.hpp"

namespace fsmh_sim {

TransportFactory ideal_transport_factory() {
    return [](const SimConfig& config) -> std::unique_ptr<Transport> {
        return std::make_unique<IdealTransport>(config, 1U);
    };
}

std::size_t partition_jobs(std::size_t total, Partition partition) {
    const std::size_t count = std::max<std::size_t>(partition.count, 1U);
    return (partition.index < total) ? (total - partition.index + count - 1U) / count : 0U;
}

namespace {

/// Jobs a fast-path worker takes at a time: 16 cases are 40-80 us of work, few enough that the
/// last chunks still share the threads evenly, many enough that claiming them is rare.
constexpr std::size_t kFastChunk = 16U;
// Control calls between two tries of CaseRunner::outcome_settled(), per model: a try costs about half
// a tick, and a settled case runs at most the period - 1 more calls. Callgrind, `sweep --grid paper
// --every 20 --models M`, M instructions: FSM for the periods 2, 3, 4, 5, 6 117.4, 112.6, 109.4, 108.8,
// 108.8 (its braking ticks are cheap next to a try); for 2, 3, 4, 5 FSM-LC 156.6, 157.0, 158.4, 160.8
// and FSM-H 127.4, 125.9, 127.0, 129.5.
std::int32_t proof_period(fsmh::Model model) {
    switch (model) {
        case fsmh::Model::fsm:
            return 5;
        case fsmh::Model::fsm_lc:
            return 2;
        default:
            return 3;
    }
}

}  // namespace

SweepResult run_sweep(const SweepRequest& request, RowsObserver* rows) {
    SweepResult out;
    const std::size_t n_cases = request.cases.size();
    const std::size_t n_models = request.models.size();
    // An observer is handed the rows on the fast path over the whole job list.
    const bool observed = (rows != nullptr) && request.fast && (request.partition.count <= 1U);
    // One column per model, each made in place (a temporary copied n_models times touched every
    // page of the largest buffer twice more) by make_rows(). Without an observer, its pages are
    // first touched on all the sweep's threads (prefault_pages), then all the rows made, before the
    // sweep. With one, the calling thread makes the rows, in job order, while the workers already
    // run: the first touch of fresh pages is the larger part of that work on a virtual machine
    // (20-60 ms of a paper-grid sweep's start, measured), and the calling thread is otherwise idle
    // between the observer's calls. `rows_made` counts the jobs whose row exists (release); a worker
    // stores a job's row through the column's base pointer (fixed by the reserve) once its row exists.
    out.results.resize(n_models);
    std::vector<CaseResult*> column_base(n_models, nullptr);
    for (std::size_t m = 0; m < n_models; ++m) {
        CaseResults& column = out.results[m];
        column.reserve(n_cases);
        if (!observed) {
            prefault_pages(column.data(), n_cases * sizeof(CaseResult), request.threads);
        }
        column_base[m] = column.data();
    }
    std::atomic<std::size_t> rows_made{0U};
    // Makes the rows of jobs [rows_made, job_end) (job j is model j / n_cases's case j % n_cases),
    // published kRowsStep at a time so that the workers wait for a few pages at most.
    constexpr std::size_t kRowsStep = 4096U;
    auto make_rows = [&](std::size_t job_end) {
        std::size_t made = rows_made.load(std::memory_order_relaxed);
        while (made < job_end) {
            const std::size_t m = made / n_cases;
            const std::size_t end = std::min({n_cases, made - m * n_cases + kRowsStep, job_end - m * n_cases});
            out.results[m].resize(end);
            made = m * n_cases + end;
            rows_made.store(made, std::memory_order_release);
        }
    };
    // The jobs of this partition: the k-th is job index + k * count (Partition).
    const std::size_t total = partition_jobs(n_cases * n_models, request.partition);
    const std::size_t job_first = request.partition.index;
    const std::size_t job_stride = std::max<std::uint32_t>(request.partition.count, 1U);
    const bool sensed = request.sensor.active();
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> done{0};
    std::atomic<bool> failed{false};
    std::mutex error_mutex;
    const auto t0 = std::chrono::steady_clock::now();
    // Observed: a flag per chunk of kFastChunk jobs, set (release) once its rows are written, from
    // which the calling thread reads how far the finished prefix reaches (acquire) while the workers run.
    const std::size_t n_chunks = (total + kFastChunk - 1U) / kFastChunk;
    std::unique_ptr<std::atomic<std::uint8_t>[]> chunk_done;
    if (observed) {
        chunk_done.reset(new std::atomic<std::uint8_t>[n_chunks]);
        for (std::size_t k = 0; k < n_chunks; ++k) {
            chunk_done[k].store(0U, std::memory_order_relaxed);
        }
    }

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
        std::vector<Sensor> sensors(sensed ? n_slots : 0U);
        // Take the next job into slot k; a case without any control call finishes at once.
        auto load = [&](std::size_t k) {
            for (;;) {
                const std::size_t nth = next.fetch_add(1);
                if (nth >= total || failed.load()) {
                    active[k] = 0U;
                    return;
                }
                const std::size_t job = job_first + nth * job_stride;
                SimConfig config = request.base;
                config.model = request.models[job / n_cases];
                job_of[k] = job;
                runners[k].start(request.cases[job % n_cases], config, nullptr);
                if (sensed) {
                    sensors[k].start(request.sensor, case_key(config.scenario, request.cases[job % n_cases]));
                }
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
                    in[k] = sensed ? sensors[k].see(runners[k].perception()) : runners[k].perception();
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
                if (request.base.fast_forward && !sensed && runners[k].inert()) {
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

    // The fast path: direct stepping, one case at a time per worker, settled cases end early.
    // A fast-path worker's store of job's row: at once unless the calling thread has not made it yet.
    auto store = [&](std::size_t job, const CaseResult& result) {
        while (job >= rows_made.load(std::memory_order_acquire)) {
            std::this_thread::yield();
        }
        column_base[job / n_cases][job % n_cases] = result;
    };
    auto fast_worker = [&]() {
        const ModelSetups setups(request.base);
        CaseRunner runner;
        fsmh::AnyState state{};
        // fsm_braking_command() and the evasive commands write only the fields that vary; the
        // rest stay zero, as in the models' own commands (one Command each: their fields differ).
        fsmh::Command known{};
        fsmh::Command known_lc{};
        fsmh::Command known_h{};
        Sensor sensor;
        // Jobs are taken kFastChunk at a time: two atomic adds per chunk (the claim and the progress
        // count), not two per case, and each thread writes its result rows in runs of that length.
        std::size_t nth = 0U;
        std::size_t chunk_first = 0U;
        std::size_t chunk_end = 0U;
        for (;; ++nth) {
            if (nth >= chunk_end) {
                done.fetch_add(chunk_end - chunk_first);
                if (observed && (chunk_end > chunk_first)) {
                    chunk_done[chunk_first / kFastChunk].store(1U, std::memory_order_release);
                }
                nth = next.fetch_add(kFastChunk);
                if (nth >= total) {
                    return;
                }
                chunk_first = nth;
                chunk_end = std::min(total, nth + kFastChunk);
            }
            const std::size_t job = job_first + nth * job_stride;
            SimConfig config = request.base;
            config.model = request.models[job / n_cases];
            const fsmh::Setup& setup = setups[config.model];
            fsmh::reset(state, config.model);
            runner.start(request.cases[job % n_cases], config, nullptr);
            if (sensed) {
                // The proofs assume the controller sees the truth: with a sensor, every tick is run.
                sensor.start(request.sensor, case_key(config.scenario, request.cases[job % n_cases]));
                while (!runner.done()) {
                    runner.apply(fsmh::step(setup, sensor.see(runner.perception()), state));
                }
                store(job, runner.finish());
                continue;
            }
            (void)runner.skip_quiet_prefix();
            // The proof is tried every `period` control calls (a reaction's wait runs several in one
            // iteration): a settled case runs at most period - 1 more.
            bool rerun = false;
            const std::int32_t period = proof_period(config.model);
            std::int32_t next_proof = runner.tick() + period;
            const bool fsm = (config.model == fsmh::Model::fsm);
            const bool fsm_lc = (config.model == fsmh::Model::fsm_lc);
            const bool fsm_h = (config.model == fsmh::Model::fsm_h);
            while (!runner.done()) {
                if (fsm && (runner.run_fsm_braking(setup, state.fsm, known, next_proof) > 0)) {
                    // Past its reaction time the FSM's command is computed here (known_command.hpp),
                    // up to the next proof's tick.
                } else if (fsm_lc && fsm_lc_evasive_command(setup, runner.perception(), state.fsm_lc, known_lc)) {
                    runner.apply_fast(known_lc);  // FSM-LC steering (known_command.hpp)
                } else if (fsm_h && (fsm_h_evasive_command(setup, runner.perception(), state.fsm_h, known_h) ||
                                     fsm_h_braking_command(setup, runner.perception(), state.fsm_h, known_h))) {
                    runner.apply_fast(known_h);  // FSM-H steering, or checking the lane or braking
                } else {
                    const fsmh::Command command = fsmh::step(setup, runner.perception(), state);
                    runner.apply_fast(command);
                    // A wait starts only at a trigger, whose command is perceiving for every fuzzy model.
                    if ((command.phase == fsmh::Phase::perceiving) &&
                        (runner.run_reaction_wait(setup, state, command) == CaseRunner::TauRun::rerun)) {
                        rerun = true;
                        break;
                    }
                }
                if (runner.tick() >= next_proof) {
                    next_proof = runner.tick() + period;
                    if (runner.outcome_settled()) {
                        runner.settle();
                    }
                }
            }
            if (rerun) {
                // The reaction wait's check failed: the case tick by tick, from the start.
                fsmh::reset(state, config.model);
                runner.start(request.cases[job % n_cases], config, nullptr);
                while (!runner.done()) {
                    runner.apply(fsmh::step(setup, runner.perception(), state));
                }
            }
            store(job, runner.finish());
        }
    };

    const std::int32_t n_threads = std::max<std::int32_t>(1, request.threads);
    std::vector<std::thread> pool;
    // Observed, every worker is a thread of the pool and the calling thread makes the rows (the
    // first of them before the workers start), then watches the chunks; otherwise every row is made
    // before the workers start.
    make_rows(observed ? std::min(n_cases * n_models, kFastChunk * static_cast<std::size_t>(n_threads))
                       : n_cases * n_models);
    for (std::int32_t t = observed ? 0 : 1; t < n_threads; ++t) {
        if (request.fast) {
            pool.emplace_back(fast_worker);
        } else {
            pool.emplace_back(worker);
        }
    }
    std::thread progress_thread;
    // The progress line's thread waits on `finished` rather than sleeping: woken when the sweep ends,
    // it does not hold the command up for the rest of a 200 ms sleep (the sweep of the paper grid's
    // three models on 2 threads, without --quiet, waited 0-200 ms idle for it at its end).
    bool finished = false;
    std::mutex finished_mutex;
    std::condition_variable finished_changed;
    if (request.progress) {
        progress_thread = std::thread([&]() {
            bool printed = false;
            std::unique_lock<std::mutex> lock(finished_mutex);
            for (;;) {
                if (finished_changed.wait_for(lock, std::chrono::milliseconds(200), [&]() { return finished; })) {
                    break;
                }
                const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                if (elapsed < 2.0) {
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
    if (observed) {
        make_rows(n_cases * n_models);
        // Hand the observer each longer finished prefix. The workers run on their own, so the
        // chunks are looked at every half millisecond (a chunk is 40-80 us of work; the observer
        // writes blocks of thousands of rows) rather than woken per chunk.
        std::size_t prefix = 0U;
        while (prefix < n_chunks) {
            const std::size_t before = prefix;
            while ((prefix < n_chunks) && (chunk_done[prefix].load(std::memory_order_acquire) != 0U)) {
                ++prefix;
            }
            if (prefix > before) {
                rows->rows_done(out, std::min(total, prefix * kFastChunk));
            } else {
                std::this_thread::sleep_for(std::chrono::microseconds(500));
            }
        }
    } else if (request.fast) {
        fast_worker();
    } else {
        worker();
    }
    for (auto& t : pool) {
        t.join();
    }
    {
        std::lock_guard<std::mutex> lock(finished_mutex);
        finished = true;
    }
    finished_changed.notify_all();
    if (progress_thread.joinable()) {
        progress_thread.join();
    }
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace fsmh_sim
