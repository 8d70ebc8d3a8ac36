// Self-test fixture: placement new only (no allocation). Taking the address of the placement
// form makes the compiler emit <new>'s inline operator new(size_t, void*) at every -O level.
// The check must reject it by default (new-delete) and accept it with --allow-placement-new.
#include <cstddef>
#include <new>

namespace fsmh_fixture {

struct Cell {
    int value;
};

using PlacementForm = void* (*)(std::size_t, void*) noexcept;

PlacementForm placement_form() noexcept { return &::operator new; }

Cell* construct_in(void* memory) noexcept { return ::new (memory) Cell{157}; }

}  // namespace fsmh_fixture
