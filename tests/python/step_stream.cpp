// fsmh — lib's own step over a recorded stream, for tests/python/test_cxx_equivalence.py.
//
// usage: step_stream MODEL PARAM_SET N TICKS PERCEPTIONS RESETS COMMANDS
//
// Reads TICKS x N fsmh::Perception records (PERCEPTIONS: the bytes of a numpy array of
// fsmh.perception_dtype, which is lib's struct byte for byte) and TICKS x N reset flags (RESETS,
// one byte each: 1 = reset that instance before this tick), steps N independent controllers of
// MODEL with fsmh::params_for_model(PARAM_SET, MODEL) through fsmh::step, and writes the
// TICKS x N fsmh::Command records to COMMANDS. No pybind11, no Python: the reference side of the
// module's bit-for-bit comparison. Exit 0 on success; 2 with one line on bad usage or I/O.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "fsmh/controllers.hpp"
#include "fsmh/params.hpp"

namespace {

int fail(const std::string& what) {
    std::fprintf(stderr, "step_stream: %s\n", what.c_str());
    return 2;
}

template <typename T>
bool read_all(const char* path, std::vector<T>& out) {
    std::FILE* f = std::fopen(path, "rb");
    if (f == nullptr) {
        return false;
    }
    const std::size_t got = std::fread(out.data(), sizeof(T), out.size(), f);
    const bool at_end = std::fgetc(f) == EOF;
    std::fclose(f);
    return got == out.size() && at_end;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 8) {
        return fail("usage: step_stream MODEL PARAM_SET N TICKS PERCEPTIONS RESETS COMMANDS");
    }
    fsmh::Model model{};
    bool known = false;
    for (std::uint8_t k = 0; k < fsmh::kModelCount; ++k) {
        if (std::strcmp(argv[1], fsmh::model_name(static_cast<fsmh::Model>(k))) == 0) {
            model = static_cast<fsmh::Model>(k);
            known = true;
        }
    }
    if (!known) {
        return fail(std::string("unknown model '") + argv[1] + "'");
    }
    const std::string set_name = argv[2];
    if (set_name != "paper" && set_name != "jrc") {
        return fail("PARAM_SET must be paper or jrc");
    }
    const fsmh::Params set = (set_name == "jrc") ? fsmh::params_jrc() : fsmh::params_paper();
    fsmh::Setup setup{};
    if (fsmh::prepare(fsmh::params_for_model(set, model), setup).status != fsmh::Status::ok) {
        return fail("the named parameter set does not prepare");
    }
    const long n = std::strtol(argv[3], nullptr, 10);
    const long ticks = std::strtol(argv[4], nullptr, 10);
    if (n <= 0 || ticks <= 0) {
        return fail("N and TICKS must be positive");
    }
    const std::size_t total = static_cast<std::size_t>(n) * static_cast<std::size_t>(ticks);
    std::vector<fsmh::Perception> perceptions(total);
    std::vector<unsigned char> resets(total);
    if (!read_all(argv[5], perceptions)) {
        return fail(std::string("cannot read ") + std::to_string(total) + " perceptions from " + argv[5]);
    }
    if (!read_all(argv[6], resets)) {
        return fail(std::string("cannot read ") + std::to_string(total) + " reset flags from " + argv[6]);
    }
    std::vector<fsmh::AnyState> states(static_cast<std::size_t>(n));
    for (fsmh::AnyState& s : states) {
        fsmh::reset(s, model);
    }
    std::vector<fsmh::Command> commands(total);
    for (std::size_t t = 0; t < static_cast<std::size_t>(ticks); ++t) {
        for (std::size_t i = 0; i < states.size(); ++i) {
            const std::size_t k = t * states.size() + i;
            if (resets[k] != 0U) {
                fsmh::reset(states[i], model);
            }
            commands[k] = fsmh::step(setup, perceptions[k], states[i]);
        }
    }
    std::FILE* f = std::fopen(argv[7], "wb");
    if (f == nullptr) {
        return fail(std::string("cannot write ") + argv[7]);
    }
    const bool written = std::fwrite(commands.data(), sizeof(fsmh::Command), total, f) == total;
    if (std::fclose(f) != 0 || !written) {
        std::remove(argv[7]);
        return fail(std::string("cannot write ") + argv[7]);
    }
    return 0;
}
