// fsmh-sim — Params fields by name and sensitivity overrides (see overrides.hpp).
#include "fsmh_sim/overrides.hpp"

#include <cstring>

#include "fsmh/controllers.hpp"
#include "fsmh_sim/outputs.hpp"

namespace fsmh_sim {

bool ParamOverrides::set(std::uint8_t field, double value) {
    for (std::size_t k = 0; k < count; ++k) {
        if (entries[k].field == field) {
            entries[k].value = value;
            return true;
        }
    }
    if (count >= kCapacity) {
        return false;
    }
    entries[count].field = field;
    entries[count].value = value;
    ++count;
    return true;
}

bool ParamOverrides::operator==(const ParamOverrides& other) const {
    if (count != other.count) {
        return false;
    }
    for (std::size_t k = 0; k < count; ++k) {
        // Bit-exact comparison: the prepared Setup must be the one for exactly these values.
        if (entries[k].field != other.entries[k].field ||
            std::memcmp(&entries[k].value, &other.entries[k].value, sizeof(double)) != 0) {
            return false;
        }
    }
    return true;
}

namespace {

/// The field's name without its unit suffix ("tau_check_lane_s" -> "tau_check_lane").
std::string without_unit(const std::string& name) {
    static const char* const kUnits[] = {"_mps3", "_mps2", "_mps", "_s", "_m"};
    for (const char* unit : kUnits) {
        const std::size_t n = std::strlen(unit);
        if (name.size() > n && name.compare(name.size() - n, n, unit) == 0) {
            return name.substr(0, name.size() - n);
        }
    }
    return name;
}

std::string range_text(const fsmh::ParamField& f) {
    return std::string(f.lo_inclusive ? "[" : "(") + format_double(static_cast<double>(f.lo)) + ", " +
           format_double(static_cast<double>(f.hi)) + (f.hi_inclusive ? "]" : ")");
}

}  // namespace

bool find_param_field(const std::string& name, std::uint8_t& field, std::string& error) {
    const auto& fields = fsmh::param_fields();
    for (std::size_t k = 0; k < fields.size(); ++k) {
        const std::string full = fields[k].name;
        if (name == full || name == without_unit(full)) {
            if (full == "dt_s") {
                error = "dt_s is the simulation's step, not a controller parameter: use --dt";
                return false;
            }
            field = static_cast<std::uint8_t>(k);
            return true;
        }
    }
    error = "'" + name + "' is no real-valued parameter of fsmh::Params (e.g. tau_s, tau_check_lane_s, b_comf_mps2; " +
            "the table is at the top of lib/include/fsmh/params.hpp) nor a sensor setting (latency, sigma_x, sigma_y, " +
            "sigma_v, sigma_vy, sigma_ego, dropout, dropout_ticks, delay_ego, seed)";
    return false;
}

void apply_overrides(const ParamOverrides& overrides, fsmh::Params& params) {
    const auto& fields = fsmh::param_fields();
    for (std::size_t k = 0; k < overrides.count; ++k) {
        const ParamOverrides::Entry& e = overrides.entries[k];
        if (e.field < fields.size()) {
            params.*(fields[e.field].member) = static_cast<fsmh::real_t>(e.value);
        }
    }
}

std::string describe_overrides(const ParamOverrides& overrides) {
    std::string out;
    const auto& fields = fsmh::param_fields();
    for (std::size_t k = 0; k < overrides.count; ++k) {
        const ParamOverrides::Entry& e = overrides.entries[k];
        out += (out.empty() ? "" : ", ") + std::string(fields[e.field].name) + "=" + format_double(e.value);
    }
    return out;
}

std::string check_params(const SimConfig& config, const fsmh::Model* models, std::size_t model_count) {
    for (std::size_t m = 0; m < model_count; ++m) {
        const fsmh::Params p = params_for(config, models[m]);
        fsmh::Setup setup{};
        const fsmh::ValidationResult v = fsmh::prepare(p, setup);
        if (v.status == fsmh::Status::ok) {
            continue;
        }
        const std::string field = (v.field != nullptr) ? v.field : "?";
        std::string value;
        std::string why;
        for (const fsmh::ParamField& f : fsmh::param_fields()) {
            if (field == f.name) {
                value = format_double(static_cast<double>(p.*(f.member)));
                why = "is out of its range " + range_text(f);
            }
        }
        if (v.status == fsmh::Status::inconsistent) {
            why = (field == "a_y_comf_mps2") ? "breaks a_y_comf_mps2 < a_y_evasive_mps2"
                  : (field == "fsm_demand_b_max_mps2") ? "breaks b_comf_mps2 < fsm_demand_b_max_mps2"
                                                        : "breaks b_comf_mps2 < b_max_mps2";
        } else if (v.status == fsmh::Status::too_many_ticks) {
            why = "is more than " + std::to_string(fsmh::kMaxDelayTicks) + " ticks at dt " +
                  format_double(1.0 / static_cast<double>(config.rate_hz)) + " s";
        } else {
            // out_of_range: the range text above (or a flag/enum field, which overrides never set)
        }
        return field + (value.empty() ? "" : " = " + value) + " " + (why.empty() ? "is invalid" : why) + " (" +
               fsmh::model_name(models[m]) + ")";
    }
    return "";
}

}  // namespace fsmh_sim
