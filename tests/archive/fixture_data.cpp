// Self-test fixture: mutable static data (.bss and .data, global and
// function-local). The check must reject it (mutable-data; with
// --strict-sections also mutable-section).
namespace fsmh_fixture {

int g_counter = 0;     // .bss (B)
int g_threshold = 5;   // .data (D)

int bump() noexcept {
    static int calls = 0;  // .bss (b)
    ++calls;
    ++g_counter;
    return g_counter + calls + g_threshold;
}

}  // namespace fsmh_fixture
