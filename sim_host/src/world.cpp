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

PositionMemo::SpeedTable& PositionMemo::speed_table(const Key& key) {
    for (std::size_t r = 0; r < recent_speed_.size(); ++r) {
        if ((recent_speed_[r] != nullptr) && (recent_speed_key_[r] == key)) {
            return *recent_speed_[r];
        }
    }
    SpeedTable& table = speed_[key];
    recent_speed_key_[1] = recent_speed_key_[0];
    recent_speed_[1] = recent_speed_[0];
    recent_speed_key_[0] = key;
    recent_speed_[0] = &table;
    return table;
}

const double* PositionMemo::constant_speed(double speed, std::size_t n_pre, std::size_t n, double rate) {
    SpeedTable& table = speed_table(Key{bits_of(speed), bits_of(rate)});
    const std::size_t main = (n > n_pre) ? n - n_pre : 0U;  // samples n_pre .. n - 1
    if ((n_pre > table.pre) || (main > table.value.size() - table.pre)) {
        // Build a longer table (twice the pre-roll and the main part at least, so that a grid's
        // growing pre-rolls rebuild it a few times, not once per case), and keep the old one:
        // cases already built point into it.
        const std::size_t pre = std::max(n_pre, 2U * table.pre);
        // At least one main sample: preroll_positions() writes the one of offset 0.
        const std::size_t main_len =
            std::max({main, std::size_t{1}, (table.value.size() > table.pre) ? table.value.size() - table.pre : 0U});
        // The table is preroll_positions() itself for the longest pre-roll, p0 = 0.0: a shorter
        // pre-roll's offsets are the window that starts pre - n_pre samples in.
        std::vector<double> value;
        preroll_positions(std::vector<double>(pre + main_len, speed), pre, 0.0, rate, value);
        if (!table.value.empty()) {
            outgrown_.push_back(std::move(table.value));
        }
        table.value = std::move(value);
        table.pre = pre;
    }
    return table.value.data() + (table.pre - n_pre);
}

const double* PositionMemo::lateral_preroll(std::size_t n_pre, double step, double rate) {
    const Key key{bits_of(step), bits_of(rate)};
    if ((last_lateral_ == nullptr) || !(key == last_lateral_key_)) {
        last_lateral_ = &lateral_[key];
        last_lateral_key_ = key;
    }
    LateralTables& tables = *last_lateral_;
    if (n_pre >= tables.by_pre.size()) {
        // Moving the vectors keeps their buffers: pointers handed out stay valid.
        tables.by_pre.resize(n_pre + 1U);
    }
    std::vector<double>& offsets = tables.by_pre[n_pre];
    if (offsets.size() != n_pre) {  // not made yet (n_pre = 0 has nothing to make)
        offsets.assign(n_pre, 0.0);
        double back = 0.0;
        for (std::size_t k = n_pre; k-- > 0;) {
            back += -(static_cast<double>(k) * (-step)) / rate;
            offsets[k] = back;
        }
    }
    return offsets.data();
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
