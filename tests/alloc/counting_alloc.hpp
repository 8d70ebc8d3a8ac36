// fsmh tests — allocation counters for the test_alloc binary.
//
// counting_alloc.cpp replaces every global operator new/new[]/delete/delete[]
// (plain, nothrow, sized, aligned) and, with the linker's --wrap, malloc,
// calloc, realloc, free, aligned_alloc and posix_memalign of every object in
// the link (this binary's code, the fsmh archive and Catch2's static main).
// Calls are counted only while the counters are armed, so Catch's own
// allocations outside a measured region do not matter. Do not use Catch
// macros inside an armed region: Catch may allocate.
#pragma once

#include <cstdint>

namespace fsmh_alloc {

struct Counts {
    std::uint64_t news;      ///< operator new / new[] (any overload)
    std::uint64_t deletes;   ///< operator delete / delete[] (any overload, nullptr included)
    std::uint64_t mallocs;   ///< malloc, calloc, realloc, aligned_alloc, posix_memalign
    std::uint64_t frees;     ///< free (nullptr included)

    std::uint64_t total() const noexcept { return news + deletes + mallocs + frees; }
};

void arm() noexcept;
void disarm() noexcept;
bool armed() noexcept;
/// Zero every counter (does not change the armed flag).
void clear() noexcept;
Counts counts() noexcept;

/// Arms the counters for a scope.
class ArmedScope {
public:
    ArmedScope() noexcept { arm(); }
    ~ArmedScope() { disarm(); }
    ArmedScope(const ArmedScope&) = delete;
    ArmedScope& operator=(const ArmedScope&) = delete;
};

}  // namespace fsmh_alloc
