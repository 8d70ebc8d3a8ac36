// fsmh fuzz self-test target: crashes on any input that starts with "FSMH"
// (its seed corpus holds one). The fuzz runner must report this as a failure:
// proof that a finding fails the test command.
#include <cstddef>
#include <cstdint>
#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if ((size >= 4U) && (std::memcmp(data, "FSMH", 4U) == 0)) {
        __builtin_trap();
    }
    return 0;
}
