// fsmh — scalar alias and small numeric helpers shared by every model.
//
// The whole library computes in one floating-point type chosen at build time
// (docs/design.md "step API"): double by default, float when FSMH_SCALAR_FLOAT is
// defined (the `float32` preset, for FPU-single MCUs). Nothing here allocates,
// throws, or touches the OS.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace fsmh {

#if defined(FSMH_SCALAR_FLOAT)
using real_t = float;
#else
using real_t = double;
#endif

/// Convert a compile-time constant (written as a double literal) to real_t
/// without -Wconversion/-Wdouble-promotion noise.
constexpr real_t R(double v) noexcept { return static_cast<real_t>(v); }

constexpr real_t kInf = std::numeric_limits<real_t>::infinity();

inline bool is_finite(real_t v) noexcept { return std::isfinite(v); }

constexpr real_t min_r(real_t a, real_t b) noexcept { return (b < a) ? b : a; }
constexpr real_t max_r(real_t a, real_t b) noexcept { return (a < b) ? b : a; }
constexpr real_t clamp_r(real_t v, real_t lo, real_t hi) noexcept {
    return max_r(lo, min_r(v, hi));
}
inline real_t abs_r(real_t v) noexcept { return std::fabs(v); }

}  // namespace fsmh
