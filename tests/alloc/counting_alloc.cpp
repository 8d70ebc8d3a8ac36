// fsmh tests — counting replacements of the global allocation functions and
// link-time wrappers of the C allocator (see counting_alloc.hpp).
//
// The replacements allocate through __real_malloc / __real_posix_memalign and
// release through __real_free, so one `new` counts once (as a new, not also as
// a malloc). The wrappers need the link options
//   -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free,
//   --wrap=aligned_alloc,--wrap=posix_memalign
// which tests/alloc/CMakeLists.txt adds.
#include "counting_alloc.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

extern "C" {
void* __real_malloc(std::size_t size);
void* __real_calloc(std::size_t count, std::size_t size);
void* __real_realloc(void* ptr, std::size_t size);
void __real_free(void* ptr);
void* __real_aligned_alloc(std::size_t alignment, std::size_t size);
int __real_posix_memalign(void** out, std::size_t alignment, std::size_t size);

void* __wrap_malloc(std::size_t size);
void* __wrap_calloc(std::size_t count, std::size_t size);
void* __wrap_realloc(void* ptr, std::size_t size);
void __wrap_free(void* ptr);
void* __wrap_aligned_alloc(std::size_t alignment, std::size_t size);
int __wrap_posix_memalign(void** out, std::size_t alignment, std::size_t size);
}

namespace {

std::atomic<bool> g_armed{false};
std::atomic<std::uint64_t> g_news{0U};
std::atomic<std::uint64_t> g_deletes{0U};
std::atomic<std::uint64_t> g_mallocs{0U};
std::atomic<std::uint64_t> g_frees{0U};

inline void bump(std::atomic<std::uint64_t>& counter) noexcept {
    if (g_armed.load(std::memory_order_relaxed)) {
        counter.fetch_add(1U, std::memory_order_relaxed);
    }
}

void* allocate(std::size_t size) noexcept {
    bump(g_news);
    return __real_malloc((size != 0U) ? size : 1U);
}

void* allocate_aligned(std::size_t size, std::align_val_t alignment) noexcept {
    bump(g_news);
    std::size_t al = static_cast<std::size_t>(alignment);
    if (al < sizeof(void*)) {
        al = sizeof(void*);
    }
    void* p = nullptr;
    if (__real_posix_memalign(&p, al, (size != 0U) ? size : 1U) != 0) {
        return nullptr;
    }
    return p;
}

void release(void* ptr) noexcept {
    bump(g_deletes);
    __real_free(ptr);
}

void* allocate_or_throw(std::size_t size) {
    void* p = allocate(size);
    if (p == nullptr) {
        throw std::bad_alloc();
    }
    return p;
}

void* allocate_aligned_or_throw(std::size_t size, std::align_val_t alignment) {
    void* p = allocate_aligned(size, alignment);
    if (p == nullptr) {
        throw std::bad_alloc();
    }
    return p;
}

}  // namespace

namespace fsmh_alloc {

void arm() noexcept { g_armed.store(true, std::memory_order_seq_cst); }
void disarm() noexcept { g_armed.store(false, std::memory_order_seq_cst); }
bool armed() noexcept { return g_armed.load(std::memory_order_seq_cst); }
void clear() noexcept {
    g_news.store(0U);
    g_deletes.store(0U);
    g_mallocs.store(0U);
    g_frees.store(0U);
}
Counts counts() noexcept { return Counts{g_news.load(), g_deletes.load(), g_mallocs.load(), g_frees.load()}; }

}  // namespace fsmh_alloc

// ------------------------------------------------------------ C allocator --

extern "C" void* __wrap_malloc(std::size_t size) {
    bump(g_mallocs);
    return __real_malloc(size);
}
extern "C" void* __wrap_calloc(std::size_t count, std::size_t size) {
    bump(g_mallocs);
    return __real_calloc(count, size);
}
extern "C" void* __wrap_realloc(void* ptr, std::size_t size) {
    bump(g_mallocs);
    return __real_realloc(ptr, size);
}
extern "C" void __wrap_free(void* ptr) {
    bump(g_frees);
    __real_free(ptr);
}
extern "C" void* __wrap_aligned_alloc(std::size_t alignment, std::size_t size) {
    bump(g_mallocs);
    return __real_aligned_alloc(alignment, size);
}
extern "C" int __wrap_posix_memalign(void** out, std::size_t alignment, std::size_t size) {
    bump(g_mallocs);
    return __real_posix_memalign(out, alignment, size);
}

// ------------------------------------------------------ operator new/delete --

void* operator new(std::size_t size) { return allocate_or_throw(size); }
void* operator new[](std::size_t size) { return allocate_or_throw(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return allocate(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return allocate(size); }
void* operator new(std::size_t size, std::align_val_t al) { return allocate_aligned_or_throw(size, al); }
void* operator new[](std::size_t size, std::align_val_t al) { return allocate_aligned_or_throw(size, al); }
void* operator new(std::size_t size, std::align_val_t al, const std::nothrow_t&) noexcept {
    return allocate_aligned(size, al);
}
void* operator new[](std::size_t size, std::align_val_t al, const std::nothrow_t&) noexcept {
    return allocate_aligned(size, al);
}

void operator delete(void* ptr) noexcept { release(ptr); }
void operator delete[](void* ptr) noexcept { release(ptr); }
void operator delete(void* ptr, const std::nothrow_t&) noexcept { release(ptr); }
void operator delete[](void* ptr, const std::nothrow_t&) noexcept { release(ptr); }
void operator delete(void* ptr, std::size_t) noexcept { release(ptr); }
void operator delete[](void* ptr, std::size_t) noexcept { release(ptr); }
void operator delete(void* ptr, std::align_val_t) noexcept { release(ptr); }
void operator delete[](void* ptr, std::align_val_t) noexcept { release(ptr); }
void operator delete(void* ptr, std::size_t, std::align_val_t) noexcept { release(ptr); }
void operator delete[](void* ptr, std::size_t, std::align_val_t) noexcept { release(ptr); }
void operator delete(void* ptr, std::align_val_t, const std::nothrow_t&) noexcept { release(ptr); }
void operator delete[](void* ptr, std::align_val_t, const std::nothrow_t&) noexcept { release(ptr); }
