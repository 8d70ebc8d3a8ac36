// Self-test fixture: a global with a dynamic initialiser (.init_array). The
// check must reject it (static-init, and mutable-data for the global itself).
namespace fsmh_fixture {

namespace {
volatile int g_seed = 3;  // volatile: the initialiser below cannot be folded
}  // namespace

int g_dynamic = g_seed + 1;

int dynamic_value() noexcept { return g_dynamic; }

}  // namespace fsmh_fixture
