// fsmh tests — thinning of the heaviest case loops in the debug (ASan + UBSan) preset.
//
// FSMH_TEST_THIN (environment; whole number 1..100, default 1): the debug test preset sets it
// (CMakePresets.json) so that a few tests which run thousands of whole cases take every
// FSMH_TEST_THIN-th of their cases there; under the sanitizers a case costs ~20x, and the release
// and float32 presets run the same tests on all of their cases (README.md "Tests per preset").
// Anything else than a whole number in 1..100 counts as 1: thinning is never more than asked for.
#pragma once

#include <cstddef>
#include <cstdlib>

namespace fsmh_test {

inline std::size_t thinning() noexcept {
    const char* text = std::getenv("FSMH_TEST_THIN");
    if (text == nullptr || *text == '\0') {
        return 1U;
    }
    char* end = nullptr;
    const long value = std::strtol(text, &end, 10);
    if (*end != '\0' || value < 1L || value > 100L) {
        return 1U;
    }
    return static_cast<std::size_t>(value);
}

}  // namespace fsmh_test
