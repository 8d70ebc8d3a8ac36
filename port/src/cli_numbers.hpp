// fsmh — whole and real numbers of a command line, for the port's programs (fsmh-ecu,
// fsmh-stimulus): the whole text must be the number (no trailing characters, no overflow).
// Private to port/src.
#pragma once

#include <cerrno>
#include <cstdlib>

namespace fsmh_port::cli {

inline bool parse_long(const char* text, long& out) {
    char* end = nullptr;
    errno = 0;
    out = std::strtol(text, &end, 10);
    return errno == 0 && end != text && *end == '\0';
}

inline bool parse_double(const char* text, double& out) {
    char* end = nullptr;
    errno = 0;
    out = std::strtod(text, &end);
    return errno == 0 && end != text && *end == '\0';
}

}  // namespace fsmh_port::cli
