// fsmh-sim — tracks and the reference's profile helpers (see world.hpp).
#include "fsmh_sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fsmh_sim {

namespace {
/// Exact zero test without -Wfloat-equal noise (the reference compares with 0 exactly).
bool is_zero(double v) { return std::fpclassify(v) == FP_ZERO; }
}  // namespace

namespace {
std::uint64_t bits_of(double v) {
    std::uint64_t b = 0;
    std::memcpy(&b, &v, sizeof b);
    return b;
}
}  // namespace

const std::vector<double>& PositionMemo::constant_speed(double speed, std::size_t n_pre, std::size_t n, double rate) {
    const Key key{bits_of(speed), n_pre, n, bits_of(rate)};
    if ((last_speed_ != nullptr) && (key == last_speed_key_)) {
        return *last_speed_;
    }
    auto it = speed_.find(key);
    if (it == speed_.end()) {
        std::vector<double> v(n, speed);
        std::vector<double> offsets;
        preroll_positions(v, n_pre, 0.0, rate, offsets);
        // preroll_positions with p0 = 0 gives 0 + back_k and running/rate + 0: the offsets themselves.
        it = speed_.emplace(key, std::move(offsets)).first;
    }
    last_speed_key_ = key;
    last_speed_ = &it->second;
    return it->second;
}

const std::vector<double>& PositionMemo::lateral_preroll(std::size_t n_pre, double step, double rate) {
    const Key key{bits_of(step), n_pre, 0U, bits_of(rate)};
    if ((last_lateral_ != nullptr) && (key == last_lateral_key_)) {
        return *last_lateral_;
    }
    auto it = lateral_.find(key);
    if (it == lateral_.end()) {
        std::vector<double> offsets(n_pre, 0.0);
        double back = 0.0;
        for (std::size_t k = n_pre; k-- > 0;) {
            back += -(static_cast<double>(k) * (-step)) / rate;
            offsets[k] = back;
        }
        it = lateral_.emplace(key, std::move(offsets)).first;
    }
    last_lateral_key_ = key;
    last_lateral_ = &it->second;
    return it->second;
}

void World::fill_to(std::size_t end) {
    // The last sample is written by the build; the loop may overwrite it (the ego's at index n - 1),
    // so a deferred fill stops before it.
    const std::size_t last = (n_samples > 0U) ? n_samples - 1U : 0U;
    // Chunks of 32 samples: one call per few control calls, not per call.
    const std::size_t target = std::min(std::max(end, filled + 32U), last);
    if (deferred.fill != nullptr && target > filled) {
        deferred.fill(*this, filled, target);
    }
    filled = std::max(filled, std::max(end, target));
}

void Track::resize(std::size_t n) {
    x.assign(n, 0.0);
    y.assign(n, 0.0);
    vx.assign(n, 0.0);
    vy.assign(n, 0.0);
}

double python_floor_div(double a, double b) {
    // CPython float_floor_div: fmod-based, then floor with the 0.5 correction.
    double mod = std::fmod(a, b);
    double div = (a - mod) / b;
    if (!is_zero(mod)) {
        if ((b < 0.0) != (mod < 0.0)) {
            mod += b;
            div -= 1.0;
        }
    }
    double floordiv;
    if (!is_zero(div)) {
        floordiv = std::floor(div);
        if (div - floordiv > 0.5) {
            floordiv += 1.0;
        }
    } else {
        floordiv = std::copysign(0.0, a / b);
    }
    return floordiv;
}

void decelerating_profile(Track& t, std::size_t n, double rate, double x0, double y0, double v0, double decel) {
    t.resize(n);
    double running = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        // numpy: v0 - arange(n) * a / freq, i.e. (k * a) / freq first; negatives replaced by 0.
        double v = v0 - (static_cast<double>(k) * decel) / rate;
        if (v < 0.0) {
            v = 0.0;
        }
        t.vx[k] = v;
        running += v;
        t.x[k] = running / rate + x0;
        t.y[k] = y0;  // cumsum of an integer zero array / freq + y0
    }
}

void lane_change_profile(Track& t, std::size_t n, double rate, double x0, double y0, double v0, double vy) {
    t.resize(n);
    std::size_t moving = 0U;
    if (!is_zero(vy)) {
        // int(np.abs(freq * y0) // np.abs(vy) + 1), truncated to the horizon.
        const double d = python_floor_div(std::fabs(rate * y0), std::fabs(vy)) + 1.0;
        moving = (d >= static_cast<double>(n)) ? n : static_cast<std::size_t>(d);
    }
    double run_x = 0.0;
    double run_y = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        t.vx[k] = v0;
        t.vy[k] = (k < moving) ? vy : 0.0;
        run_x += v0;
        run_y += t.vy[k];
        t.x[k] = run_x / rate + x0;
        t.y[k] = run_y / rate + y0;
    }
}

void preroll_positions(const std::vector<double>& v, std::size_t n_pre, double p0, double rate,
                       std::vector<double>& pos) {
    pos.assign(v.size(), 0.0);
    double back = 0.0;
    for (std::size_t k = n_pre; k-- > 0;) {
        back += -v[k] / rate;
        pos[k] = p0 + back;
    }
    pos[n_pre] = p0;
    double running = 0.0;
    for (std::size_t k = n_pre + 1; k < v.size(); ++k) {
        running += v[k];
        pos[k] = running / rate + p0;
    }
}

}  // namespace fsmh_sim
