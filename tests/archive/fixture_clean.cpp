// Self-test fixture for check_archive_symbols.sh: what lib/ code looks like
// (a pure function and a read-only table). The check must accept it.
#include <cstdint>

namespace fsmh_fixture {

namespace {
constexpr std::int32_t kTable[8] = {1, 1, 2, 3, 5, 8, 13, 21};
}  // namespace

std::int32_t clean_lookup(std::uint32_t i) noexcept { return kTable[i & 7U] * 2; }

const char* clean_name(std::uint32_t i) noexcept { return ((i & 1U) != 0U) ? "odd" : "even"; }

}  // namespace fsmh_fixture
