// fsmh-sim — an allocator for the sweep's large buffers (the result rows of every case and model):
// blocks of 4 MiB and more are mapped 2 MiB-aligned and offered to the kernel's transparent huge
// pages (madvise), so that their first touch costs one fault per 2 MiB instead of one per 4 KiB.
// On a virtual machine a 4 KiB fault costs 10-15 us: the 36 MB of the paper grid's three-model
// result rows took about 130 ms to touch, serially, before any case ran (README "Speed").
// Smaller blocks come from operator new. Host code only: lib/ never allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

namespace fsmh_sim {

/// Blocks from this size on are mapped on their own.
constexpr std::size_t kLargeBlockBytes = std::size_t{4} << 20U;

/// `bytes` of storage aligned for any scalar type; throws std::bad_alloc when none is left.
void* allocate_large(std::size_t bytes);
/// Give back a block of allocate_large(bytes), with the same `bytes`.
void release_large(void* block, std::size_t bytes) noexcept;

/// Ask for transparent huge pages on the 2 MiB-aligned part of [block, block + bytes) (advice only;
/// for buffers of a standard container, whose allocation this cannot place).
void advise_large_pages(const void* block, std::size_t bytes) noexcept;

/// Write a zero byte at block + k * 4096 for every k with k * 4096 < bytes (every page of the range
/// when `block` is page-aligned, as allocate_large's mappings are), the range cut into `threads`
/// slices each touched by its own thread: the kernel zeroes a fresh page at its first touch (on a
/// virtual machine the larger part of making the rows, and serial if the thread that constructs them
/// does it). Call it on storage that holds no objects yet (a vector's reserved capacity).
void prefault_pages(void* block, std::size_t bytes, std::int32_t threads);

/// v.reserve(n), with the new storage's aligned part on huge pages before anything touches it.
template <typename T, typename A>
void reserve_large(std::vector<T, A>& v, std::size_t n) {
    if (n > v.capacity()) {
        v.reserve(n);
        advise_large_pages(v.data(), v.capacity() * sizeof(T));
    }
}

template <typename T>
struct LargePageAllocator {
    using value_type = T;
    LargePageAllocator() noexcept = default;
    template <typename U>
    explicit LargePageAllocator(const LargePageAllocator<U>& /*other*/) noexcept {}
    T* allocate(std::size_t n) {
        if (n > static_cast<std::size_t>(-1) / sizeof(T)) {
            throw std::bad_array_new_length();
        }
        return static_cast<T*>(allocate_large(n * sizeof(T)));
    }
    void deallocate(T* p, std::size_t n) noexcept { release_large(p, n * sizeof(T)); }
    template <typename U>
    bool operator==(const LargePageAllocator<U>& /*other*/) const noexcept {
        return true;
    }
    template <typename U>
    bool operator!=(const LargePageAllocator<U>& /*other*/) const noexcept {
        return false;
    }
};

}  // namespace fsmh_sim
