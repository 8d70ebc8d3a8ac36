// fsmh-sim — FNV-1a, 64 bits, fed in pieces: the case key (sensor.cpp), the study fingerprint
// (study.cpp) and the shard files' checksum (distribute.cpp). Not cryptographic: it tells apart
// different inputs and catches damaged files, nothing more.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace fsmh_sim {

class Fnv64 {
public:
    void bytes(const void* data, std::size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (std::size_t k = 0; k < n; ++k) {
            h_ ^= p[k];
            h_ *= 0x100000001B3ULL;
        }
    }
    /// The value's bytes in little-endian order, whatever the host's.
    void integer(std::uint64_t v) {
        unsigned char b[8];
        for (unsigned k = 0; k < 8U; ++k) {
            b[k] = static_cast<unsigned char>((v >> (8U * k)) & 0xFFU);
        }
        bytes(b, sizeof(b));
    }
    void text(const std::string& s) {
        integer(s.size());
        bytes(s.data(), s.size());
    }
    std::uint64_t value() const { return h_; }

private:
    std::uint64_t h_ = 0xCBF29CE484222325ULL;
};

}  // namespace fsmh_sim
