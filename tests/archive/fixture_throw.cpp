// Self-test fixture: throws and catches. The check must reject it
// (exceptions: __cxa_allocate_exception, __cxa_throw, __gxx_personality_v0;
// rtti: typeinfo for int).
namespace fsmh_fixture {

int checked(int v) {
    if (v < 0) {
        throw v;
    }
    return v;
}

int guarded(int v) noexcept {
    try {
        return checked(v);
    } catch (int e) {
        return -e;
    }
}

}  // namespace fsmh_fixture
