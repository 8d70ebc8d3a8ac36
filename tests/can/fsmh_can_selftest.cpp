// fsmh-can-selftest: host helper of the can tests.
//
//   fsmh-can-selftest metadata OUT.json
//       the generated codec's metadata tables (kMessages, kSignals) as JSON,
//       for tests/can/check_dbc.py to compare with its own parse of fsmh.dbc;
//   fsmh-can-selftest frames OUT.log OUT.json
//       encodes 20 value sets of every message (slot 0: the DBC lists slot-0
//       ids) with the generated codec, writes them as a can-utils candump log
//       "(sec.usec) vcan0 ID#DATA" and the physical values as JSON, for
//       tests/can/check_canmatrix.py to decode with canmatrix.
//
// Exit status 0 on success, 1 on an I/O or encode failure, 2 on a usage error.
// Output files are written to a temporary name and renamed: never half-written.
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "can_fields.hpp"
#include "fsmh_can/fsmh_codec.hpp"

namespace {

using fsmh_can::EncodeStatus;
using fsmh_can::Frame;
using fsmh_can::SignalInfo;
using fsmh_can_test::real_t;
namespace msg = fsmh_can::msg;

std::string json_string(const char* s) {
    std::string out = "\"";
    for (const char* p = s; *p != '\0'; ++p) {
        const char c = *p;
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20U) {
            char buf[8];
            std::snprintf(buf, sizeof(buf), "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
            out += buf;
        } else {
            out += c;
        }
    }
    return out + "\"";
}

std::string json_double(double v) {
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.17g", v);
    return buf;
}

const char* kind_name(fsmh_can::SignalKind k) {
    switch (k) {
        case fsmh_can::SignalKind::crc: return "crc";
        case fsmh_can::SignalKind::counter: return "counter";
        case fsmh_can::SignalKind::scaled: return "scaled";
        case fsmh_can::SignalKind::integer: return "integer";
        case fsmh_can::SignalKind::enumeration: return "enumeration";
    }
    return "unknown";
}

const char* scalar_name() {
#if defined(FSMH_SCALAR_FLOAT)
    return "float";
#else
    return "double";
#endif
}

bool write_file(const std::string& path, const std::string& text) {
    const std::string tmp = path + ".tmp";
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f == nullptr) {
        std::fprintf(stderr, "fsmh-can-selftest: cannot write %s\n", tmp.c_str());
        return false;
    }
    const bool ok = std::fwrite(text.data(), 1U, text.size(), f) == text.size();
    const bool closed = std::fclose(f) == 0;
    if (!ok || !closed || std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::fprintf(stderr, "fsmh-can-selftest: cannot write %s\n", path.c_str());
        std::remove(tmp.c_str());
        return false;
    }
    return true;
}

int metadata(const std::string& out) {
    std::string j = "{\n  \"scalar\": \"" + std::string(scalar_name()) + "\",\n  \"messages\": [\n";
    for (std::uint8_t i = 0U; i < fsmh_can::kMessageCount; ++i) {
        const fsmh_can::MessageInfo& m = fsmh_can::kMessages[i];
        j += "    {\"name\": " + json_string(m.name) + ", \"base_id\": " + std::to_string(m.base_id) +
             ", \"dlc\": " + std::to_string(m.dlc) + ", \"slots\": " + std::to_string(m.slots) +
             ", \"cycle_ms\": " + std::to_string(m.cycle_ms) + ", \"on_change\": " + std::to_string(m.on_change) +
             ", \"from_sim\": " + std::to_string(m.from_sim) + ", \"comment\": " + json_string(m.comment) +
             ",\n     \"signals\": [\n";
        for (std::uint32_t k = 0U; k < m.signal_count; ++k) {
            const SignalInfo& s = fsmh_can::kSignals[m.first_signal + k];
            if (s.message != i) {
                std::fprintf(stderr, "fsmh-can-selftest: signal %s has message index %u, expected %u\n", s.name,
                             static_cast<unsigned>(s.message), static_cast<unsigned>(i));
                return 1;
            }
            j += "      {\"name\": " + json_string(s.name) + ", \"start_bit\": " + std::to_string(s.start_bit) +
                 ", \"length\": " + std::to_string(s.length) + ", \"is_signed\": " + std::to_string(s.is_signed) +
                 ", \"kind\": \"" + kind_name(s.kind) + "\", \"factor\": " + json_double(s.factor) +
                 ", \"offset\": " + json_double(s.offset) + ", \"min\": " + json_double(s.min) +
                 ", \"max\": " + json_double(s.max) + ", \"raw_min\": " + std::to_string(s.raw_min) +
                 ", \"raw_max\": " + std::to_string(s.raw_max) + ", \"divisor\": " + std::to_string(s.divisor) +
                 ", \"unit\": " + json_string(s.unit) + ", \"comment\": " + json_string(s.comment) +
                 ", \"mux\": " + std::to_string(s.mux) + "}" +
                 (k + 1U < m.signal_count ? ",\n" : "\n");
        }
        j += std::string("     ]}") + (i + 1U < fsmh_can::kMessageCount ? ",\n" : "\n");
    }
    j += "  ]\n}\n";
    return write_file(out, j) ? 0 : 1;
}

struct Output {
    std::string log;
    std::string json;
    std::uint64_t index = 0U;
    bool first = true;
};

/// Value of field f for value set `set`: 0 all-min, 1 all-max, 2 zero (or
/// min), else random in range.
template <class M>
void set_field(const fsmh_can_test::Field<M>& f, const SignalInfo& s, int set, std::int64_t step_in, M& m,
               std::mt19937_64& rng) {
    std::int64_t raw = 0;
    if (set == 0) {
        raw = s.raw_min + step_in;
    } else if (set == 1) {
        raw = s.raw_max - step_in;
    } else if (set == 2) {
        raw = (s.raw_min <= 0 && s.raw_max >= 0) ? 0 : s.raw_min;
    } else {
        if (f.is_real) {
            std::uniform_real_distribution<double> d(s.min + 2.0 * s.factor, s.max - 2.0 * s.factor);
            f.set(m, static_cast<double>(static_cast<real_t>(d(rng))));
            return;
        }
        raw = std::uniform_int_distribution<std::int64_t>(s.raw_min, s.raw_max)(rng);
    }
    f.set(m, f.is_real ? static_cast<double>(fsmh_can_test::exact_phys(s, raw)) : static_cast<double>(raw));
}

template <class M>
bool emit_message(Output& out, std::mt19937_64& rng) {
    const auto fs = fsmh_can_test::fields<M>();
    std::uint8_t counter = 0U;
    for (int set = 0; set < 20; ++set) {
        M m{};
        Frame f{};
        EncodeStatus st = EncodeStatus::saturated;
        // The extremes: in float the real_t nearest raw_max/N may round past
        // raw_max; step inwards until the encoder reports ok.
        for (std::int64_t step_in = 0; step_in < 8 && st != EncodeStatus::ok; ++step_in) {
            std::mt19937_64 rng_copy = rng;
            for (const auto& fd : fs) {
                const SignalInfo* s = fsmh_can_test::signal_info<M>(fd.name);
                if (s == nullptr) {
                    std::fprintf(stderr, "fsmh-can-selftest: no metadata for %s.%s\n", M::kName, fd.name);
                    return false;
                }
                set_field(fd, *s, set, step_in, m, rng_copy);
            }
            st = fsmh_can::encode(m, counter, 0U, f);
            if (st == EncodeStatus::ok) {
                rng = rng_copy;
            }
        }
        if (st != EncodeStatus::ok) {
            std::fprintf(stderr, "fsmh-can-selftest: %s value set %d: encode status %s\n", M::kName, set,
                         fsmh_can::encode_status_name(st));
            return false;
        }
        const std::uint64_t usec = std::uint64_t{1700000000U} * 1000000U + out.index * 1000U;
        char line[64];
        std::snprintf(line, sizeof(line), "(%" PRIu64 ".%06" PRIu64 ") vcan0 %03X#",
                      static_cast<std::uint64_t>(usec / 1000000U), static_cast<std::uint64_t>(usec % 1000000U),
                      static_cast<unsigned>(f.id));
        out.log += line;
        for (std::uint32_t i = 0U; i < f.dlc; ++i) {
            char hex[4];
            std::snprintf(hex, sizeof(hex), "%02X", static_cast<unsigned>(f.data[i]));
            out.log += hex;
        }
        out.log += "\n";
        out.json += out.first ? "    " : ",\n    ";
        out.first = false;
        out.json += "{\"line\": " + std::to_string(out.index + 1U) + ", \"message\": " + json_string(M::kName) +
                    ", \"id\": " + std::to_string(f.id) + ", \"counter\": " + std::to_string(counter) +
                    ", \"signals\": {";
        for (std::size_t i = 0; i < fs.size(); ++i) {
            out.json += (i == 0 ? "" : ", ") + json_string(fs[i].name) + ": ";
            out.json += fs[i].is_real ? json_double(fs[i].get(m))
                                      : std::to_string(static_cast<std::int64_t>(fs[i].get(m)));
        }
        out.json += "}}";
        ++out.index;
        counter = static_cast<std::uint8_t>((counter + 1U) & 0x0FU);
    }
    return true;
}

int frames(const std::string& log_path, const std::string& json_path) {
    Output out;
    out.json = "{\n  \"scalar\": \"" + std::string(scalar_name()) + "\",\n  \"frames\": [\n";
    std::mt19937_64 rng(0xF5A1CA17ULL);
    const bool ok = emit_message<msg::Sync>(out, rng) && emit_message<msg::EgoLong>(out, rng) &&
                    emit_message<msg::EgoLat>(out, rng) && emit_message<msg::ObjectPos>(out, rng) &&
                    emit_message<msg::ObjectMotion>(out, rng) && emit_message<msg::ObjectSize>(out, rng) && emit_message<msg::Command>(out, rng) &&
                    emit_message<msg::ExplainPfs>(out, rng) && emit_message<msg::ExplainCfs>(out, rng) &&
                    emit_message<msg::ExplainPfsLc>(out, rng) && emit_message<msg::ExplainCfsLc>(out, rng) &&
                    emit_message<msg::ExplainLat>(out, rng) && emit_message<msg::ExplainRule>(out, rng) &&
                    emit_message<msg::EcuStatus>(out, rng);
    if (!ok) {
        return 1;
    }
    out.json += "\n  ]\n}\n";
    return (write_file(log_path, out.log) && write_file(json_path, out.json)) ? 0 : 1;
}

int usage() {
    std::fprintf(stderr,
                 "usage: fsmh-can-selftest metadata OUT.json\n"
                 "       fsmh-can-selftest frames OUT.log OUT.json\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 3 && std::strcmp(argv[1], "metadata") == 0) {
        return metadata(argv[2]);
    }
    if (argc == 4 && std::strcmp(argv[1], "frames") == 0) {
        return frames(argv[2], argv[3]);
    }
    return usage();
}
