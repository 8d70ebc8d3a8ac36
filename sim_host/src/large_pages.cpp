// fsmh-sim — large buffers on transparent huge pages (see large_pages.hpp).
#include "fsmh_sim/large_pages.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <thread>
#include <vector>

namespace fsmh_sim {

namespace {
constexpr std::size_t kHugePageBytes = std::size_t{2} << 20U;

std::size_t round_up(std::size_t bytes) { return (bytes + kHugePageBytes - 1U) & ~(kHugePageBytes - 1U); }
}  // namespace

void* allocate_large(std::size_t bytes) {
    if (bytes < kLargeBlockBytes) {
        return ::operator new(bytes);
    }
    const std::size_t size = round_up(bytes);
    if (size < bytes) {
        throw std::bad_alloc();
    }
    // Map one huge page more than needed and cut the mapping down to a 2 MiB-aligned block.
    void* const mapped =
        mmap(nullptr, size + kHugePageBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (mapped == MAP_FAILED) {
        throw std::bad_alloc();
    }
    const auto base = reinterpret_cast<std::uintptr_t>(mapped);
    const std::uintptr_t aligned = (base + kHugePageBytes - 1U) & ~static_cast<std::uintptr_t>(kHugePageBytes - 1U);
    if (aligned > base) {
        (void)munmap(mapped, aligned - base);
    }
    const std::uintptr_t tail = aligned + size;
    const std::uintptr_t end = base + size + kHugePageBytes;
    if (end > tail) {
        (void)munmap(reinterpret_cast<void*>(tail), end - tail);
    }
    // Advice only: without transparent huge pages (or with them off) the block is plain pages.
    (void)madvise(reinterpret_cast<void*>(aligned), size, MADV_HUGEPAGE);
    return reinterpret_cast<void*>(aligned);
}

void advise_large_pages(const void* block, std::size_t bytes) noexcept {
    const auto begin = reinterpret_cast<std::uintptr_t>(block);
    const std::uintptr_t first = (begin + kHugePageBytes - 1U) & ~static_cast<std::uintptr_t>(kHugePageBytes - 1U);
    const std::uintptr_t last = (begin + bytes) & ~static_cast<std::uintptr_t>(kHugePageBytes - 1U);
    if ((bytes >= kLargeBlockBytes) && (last > first)) {
        (void)madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
    }
}

void prefault_pages(void* block, std::size_t bytes, std::int32_t threads) {
    constexpr std::size_t kPageBytes = 4096U;
    volatile unsigned char* const bytes_of = static_cast<unsigned char*>(block);
    const std::size_t pages = (bytes + kPageBytes - 1U) / kPageBytes;
    const std::size_t n_threads =
        std::min<std::size_t>(static_cast<std::size_t>(std::max<std::int32_t>(threads, 1)), std::max<std::size_t>(pages, 1U));
    auto touch = [&](std::size_t slice) {
        const std::size_t first = pages * slice / n_threads;
        const std::size_t end = pages * (slice + 1U) / n_threads;
        for (std::size_t page = first; page < end; ++page) {
            bytes_of[page * kPageBytes] = 0U;
        }
    };
    std::vector<std::thread> pool;
    for (std::size_t slice = 1; slice < n_threads; ++slice) {
        pool.emplace_back(touch, slice);
    }
    touch(0U);
    for (std::thread& t : pool) {
        t.join();
    }
}

void release_large(void* block, std::size_t bytes) noexcept {
    if (block == nullptr) {
        return;
    }
    if (bytes < kLargeBlockBytes) {
        ::operator delete(block);
        return;
    }
    (void)munmap(block, round_up(bytes));
}

}  // namespace fsmh_sim
