// Self-test fixture: a polymorphic class, typeid and dynamic_cast. The check
// must reject it (rtti: typeinfo and vtable symbols).
#include <typeinfo>

namespace fsmh_fixture {

struct Shape {
    virtual ~Shape() = default;
    virtual int corners() const noexcept { return 0; }
};

struct Square : Shape {
    int corners() const noexcept override { return 4; }
};

bool is_square(const Shape& s) noexcept { return dynamic_cast<const Square*>(&s) != nullptr; }

const char* shape_name(const Shape& s) noexcept { return typeid(s).name(); }

int square_corners() noexcept {
    Square sq;
    const Shape& s = sq;
    return s.corners();
}

}  // namespace fsmh_fixture
