// Self-test fixture: calls malloc and free. The check must reject it (heap).
#include <cstdlib>

namespace fsmh_fixture {

void* heap_acquire(std::size_t n) noexcept { return std::malloc(n); }

void heap_release(void* p) noexcept { std::free(p); }

}  // namespace fsmh_fixture
