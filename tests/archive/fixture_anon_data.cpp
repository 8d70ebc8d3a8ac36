// Self-test fixture: writable data that no symbol names. A function-local
// `const` array of structs holding pointers is initialised from an anonymous
// image that GCC places in .data (the pattern of validate()'s kRules table in
// lib/src/params.cpp). nm shows nothing mutable; the section scan must report
// it (mutable-section, fatal with --strict-sections). `static constexpr`
// would put the table in .data.rel.ro/.rodata instead.
namespace fsmh_fixture {

struct Limits {
    double f[12];
};

namespace {
struct Rule {
    const char* name;
    double lo;
    double hi;
    int index;
    bool lo_inclusive;
    bool hi_inclusive;
};
}  // namespace

const char* first_bad(const Limits& p) noexcept {
    const Rule kRules[] = {
        {"f0", 0.0, 1.0, 0, true, true},     {"f1", 0.0, 2.0, 1, true, false},  {"f2", -1.0, 1.0, 2, false, true},
        {"f3", 0.5, 2.0, 3, true, true},     {"f4", 0.0, 1.0, 4, true, true},   {"f5", 0.0, 2.0, 5, true, false},
        {"f6", -1.0, 1.0, 6, false, true},   {"f7", 0.5, 2.0, 7, true, true},   {"f8", 0.0, 1.0, 8, true, true},
        {"f9", 0.0, 2.0, 9, true, false},    {"f10", -1.0, 1.0, 10, false, true}, {"f11", 0.5, 2.0, 11, true, true},
    };
    for (const Rule& r : kRules) {
        const double v = p.f[r.index];
        const bool lo_ok = r.lo_inclusive ? (v >= r.lo) : (v > r.lo);
        const bool hi_ok = r.hi_inclusive ? (v <= r.hi) : (v < r.hi);
        if (!(lo_ok && hi_ok)) {
            return r.name;
        }
    }
    return "";
}

}  // namespace fsmh_fixture
