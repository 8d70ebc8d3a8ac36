// fsmh — can-utils log format (see candump_log.hpp).
#include "fsmh_port/candump_log.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

namespace fsmh_port {

namespace {

constexpr std::uint32_t kSffMax = 0x7FFU;
constexpr std::uint32_t kErrFlag = 0x20000000U;  // CAN_ERR_FLAG
constexpr std::int64_t kMaxSeconds = 9223372035;  // (INT64_MAX - 999999999) / 1e9, rounded down

bool is_blank(char c) noexcept { return (c == ' ') || (c == '\t'); }
bool is_end(char c) noexcept { return (c == '\0') || (c == '\n') || (c == '\r'); }

int hex_value(char c) noexcept {
    if ((c >= '0') && (c <= '9')) {
        return c - '0';
    }
    if ((c >= 'A') && (c <= 'F')) {
        return c - 'A' + 10;
    }
    if ((c >= 'a') && (c <= 'f')) {
        return c - 'a' + 10;
    }
    return -1;
}

const char kHex[] = "0123456789ABCDEF";

}  // namespace

const char* candump_parse_text(CandumpParse r) noexcept {
    switch (r) {
        case CandumpParse::ok:
            return "ok";
        case CandumpParse::not_a_frame_line:
            return "not a frame line (must start with '(')";
        case CandumpParse::bad_timestamp:
            return "bad timestamp (expected \"(SECONDS.UUUUUU)\" with 6 decimals)";
        case CandumpParse::timestamp_range:
            return "timestamp out of range";
        case CandumpParse::missing_interface:
            return "missing interface name";
        case CandumpParse::interface_too_long:
            return "interface name too long";
        case CandumpParse::missing_frame:
            return "missing frame (expected ID#DATA)";
        case CandumpParse::bad_identifier:
            return "bad identifier (expected 3 hex digits 000..7FF and '#')";
        case CandumpParse::bad_data:
            return "bad data (expected pairs of hex digits)";
        case CandumpParse::too_much_data:
            return "more than 8 data bytes in a classical frame";
        case CandumpParse::trailing_garbage:
            return "unexpected text after the frame";
        case CandumpParse::extended_frame:
            return "extended (29-bit) identifier not supported";
        case CandumpParse::error_frame:
            return "error frame not supported";
        case CandumpParse::remote_frame:
            return "remote (RTR) frame not supported";
        case CandumpParse::fd_frame:
            return "CAN FD/XL frame not supported";
        case CandumpParse::raw_dlc:
            return "classical frame with DLC above 8 not supported";
    }
    return "unknown parse result";
}

bool candump_parse_is_unsupported(CandumpParse r) noexcept {
    return (r == CandumpParse::extended_frame) || (r == CandumpParse::error_frame) ||
           (r == CandumpParse::remote_frame) || (r == CandumpParse::fd_frame) || (r == CandumpParse::raw_dlc);
}

CandumpParse parse_candump_line_ex(const char* line, TimedFrame& out, char* iface, std::size_t iface_len) noexcept {
    std::memset(&out, 0, sizeof(out));
    if ((iface != nullptr) && (iface_len > 0U)) {
        iface[0] = '\0';
    }
    if ((line == nullptr) || (line[0] != '(')) {
        return CandumpParse::not_a_frame_line;
    }
    const char* p = line + 1;

    // (SECONDS.UUUUUU)
    std::int64_t sec = 0;
    int sec_digits = 0;
    while ((*p >= '0') && (*p <= '9')) {
        if (sec > kMaxSeconds) {
            return CandumpParse::timestamp_range;
        }
        sec = sec * 10 + static_cast<std::int64_t>(*p - '0');
        ++sec_digits;
        ++p;
    }
    if ((sec_digits == 0) || (*p != '.')) {
        return CandumpParse::bad_timestamp;
    }
    ++p;
    std::int64_t usec = 0;
    for (int k = 0; k < 6; ++k) {
        if ((*p < '0') || (*p > '9')) {
            return CandumpParse::bad_timestamp;
        }
        usec = usec * 10 + static_cast<std::int64_t>(*p - '0');
        ++p;
    }
    if (*p != ')') {
        return CandumpParse::bad_timestamp;
    }
    if (sec > kMaxSeconds) {
        return CandumpParse::timestamp_range;
    }
    ++p;

    // interface
    if (!is_blank(*p)) {
        return is_end(*p) ? CandumpParse::missing_interface : CandumpParse::bad_timestamp;
    }
    while (is_blank(*p)) {
        ++p;
    }
    const char* name = p;
    while (!is_blank(*p) && !is_end(*p)) {
        ++p;
    }
    const std::size_t name_len = static_cast<std::size_t>(p - name);
    if (name_len == 0U) {
        return CandumpParse::missing_interface;
    }
    if ((name_len > kCandumpIfaceMax) || ((iface != nullptr) && (iface_len > 0U) && (name_len >= iface_len))) {
        return CandumpParse::interface_too_long;
    }

    // frame
    while (is_blank(*p)) {
        ++p;
    }
    if (is_end(*p)) {
        return CandumpParse::missing_frame;
    }
    const char* f = p;
    std::size_t hash = 0U;
    while (!is_blank(f[hash]) && !is_end(f[hash]) && (f[hash] != '#')) {
        ++hash;
    }
    if (f[hash] != '#') {
        return CandumpParse::bad_identifier;
    }
    std::uint32_t id = 0U;
    for (std::size_t k = 0U; k < hash; ++k) {
        const int v = hex_value(f[k]);
        if (v < 0) {
            return CandumpParse::bad_identifier;
        }
        id = (id << 4U) | static_cast<std::uint32_t>(v);
    }
    if (hash == 8U) {
        return ((id & kErrFlag) != 0U) ? CandumpParse::error_frame : CandumpParse::extended_frame;
    }
    if ((hash != 3U) || (id > kSffMax)) {
        return CandumpParse::bad_identifier;
    }
    p = f + hash + 1U;
    if ((*p == 'R') || (*p == 'r')) {
        return CandumpParse::remote_frame;
    }
    if (*p == '#') {
        return CandumpParse::fd_frame;
    }
    std::uint8_t dlc = 0U;
    std::uint8_t data[fsmh_can::kMaxDlc] = {0U, 0U, 0U, 0U, 0U, 0U, 0U, 0U};
    for (;;) {
        if ((*p == '.') && (dlc > 0U)) {
            ++p;  // optional separator between bytes
        }
        if (is_blank(*p) || is_end(*p) || (*p == '_')) {
            break;
        }
        const int hi = hex_value(p[0]);
        const int lo = (hi >= 0) ? hex_value(p[1]) : -1;
        if ((hi < 0) || (lo < 0)) {
            return CandumpParse::bad_data;
        }
        if (dlc == fsmh_can::kMaxDlc) {
            return CandumpParse::too_much_data;
        }
        data[dlc] = static_cast<std::uint8_t>((hi << 4) | lo);
        ++dlc;
        p += 2;
    }
    if (*p == '_') {
        // len8_dlc suffix of newer can-utils: "_9".."_F" after 8 data bytes.
        return ((dlc == fsmh_can::kMaxDlc) && (hex_value(p[1]) > 8)) ? CandumpParse::raw_dlc : CandumpParse::bad_data;
    }
    if ((p > f) && (p[-1] == '.')) {
        return CandumpParse::bad_data;  // "123#11." (dangling separator)
    }

    // optional " R" / " T" (candump -x), then the end of the line
    while (is_blank(*p)) {
        ++p;
    }
    if (((*p == 'R') || (*p == 'T')) && (is_blank(p[1]) || is_end(p[1]))) {
        ++p;
        while (is_blank(*p)) {
            ++p;
        }
    }
    if (*p == '\r') {
        ++p;
    }
    if (*p == '\n') {
        ++p;
    }
    if (*p != '\0') {
        return CandumpParse::trailing_garbage;
    }

    out.frame.id = id;
    out.frame.dlc = dlc;
    std::memcpy(out.frame.data.data(), data, sizeof(data));
    out.rx_time_ns = sec * 1000000000 + usec * 1000;
    if ((iface != nullptr) && (iface_len > 0U)) {
        std::memcpy(iface, name, name_len);
        iface[name_len] = '\0';
    }
    return CandumpParse::ok;
}

bool parse_candump_line(const char* line, TimedFrame& out, char* iface, std::size_t iface_len,
                        const char** reason) noexcept {
    const CandumpParse r = parse_candump_line_ex(line, out, iface, iface_len);
    if (reason != nullptr) {
        *reason = (r == CandumpParse::ok) ? nullptr : candump_parse_text(r);
    }
    return r == CandumpParse::ok;
}

int format_candump_line(char* buf, std::size_t len, std::int64_t t_us, const char* iface,
                        const fsmh_can::Frame& frame) noexcept {
    if ((buf == nullptr) || (len == 0U)) {
        return -1;
    }
    buf[0] = '\0';
    if ((t_us < 0) || (iface == nullptr) || (frame.id > kSffMax) || (frame.dlc > fsmh_can::kMaxDlc)) {
        return -1;
    }
    const std::size_t name_len = std::strlen(iface);
    if ((name_len == 0U) || (name_len > kCandumpIfaceMax)) {
        return -1;
    }
    for (std::size_t k = 0U; k < name_len; ++k) {
        if (is_blank(iface[k]) || is_end(iface[k])) {
            return -1;
        }
    }

    // "(%010llu.%06llu) " written by hand: no locale, no allocation.
    char tmp[kCandumpLineMax];
    std::size_t n = 0U;
    tmp[n++] = '(';
    std::uint64_t sec = static_cast<std::uint64_t>(t_us / 1000000);
    std::uint64_t usec = static_cast<std::uint64_t>(t_us % 1000000);
    char digits[20];
    std::size_t nd = 0U;
    do {
        digits[nd++] = static_cast<char>('0' + static_cast<int>(sec % 10U));
        sec /= 10U;
    } while (sec != 0U);
    for (std::size_t k = nd; k < 10U; ++k) {
        tmp[n++] = '0';
    }
    while (nd > 0U) {
        tmp[n++] = digits[--nd];
    }
    tmp[n++] = '.';
    for (std::size_t k = 0U; k < 6U; ++k) {
        tmp[n + 5U - k] = static_cast<char>('0' + static_cast<int>(usec % 10U));
        usec /= 10U;
    }
    n += 6U;
    tmp[n++] = ')';
    tmp[n++] = ' ';
    std::memcpy(&tmp[n], iface, name_len);
    n += name_len;
    tmp[n++] = ' ';
    tmp[n++] = kHex[(frame.id >> 8U) & 0xFU];
    tmp[n++] = kHex[(frame.id >> 4U) & 0xFU];
    tmp[n++] = kHex[frame.id & 0xFU];
    tmp[n++] = '#';
    for (std::size_t k = 0U; k < frame.dlc; ++k) {
        tmp[n++] = kHex[(frame.data[k] >> 4U) & 0xFU];
        tmp[n++] = kHex[frame.data[k] & 0xFU];
    }
    if (n + 1U > len) {
        return -1;
    }
    std::memcpy(buf, tmp, n);
    buf[n] = '\0';
    return static_cast<int>(n);
}

// ------------------------------------------------------------ CandumpWriter --

CandumpWriter::~CandumpWriter() { abandon(); }

bool CandumpWriter::open(const std::string& path, std::string& error) {
    abandon();
    error.clear();
    error_.clear();
    lines_ = 0U;
    if (path.empty()) {
        error = "candump log: empty output path";
        return false;
    }
    path_ = path;
    tmp_path_ = path + ".tmp." + std::to_string(static_cast<long long>(::getpid()));
    file_ = std::fopen(tmp_path_.c_str(), "w");
    if (file_ == nullptr) {
        const int err = errno;
        error = tmp_path_ + ": cannot create (" + std::strerror(err) + ")";
        tmp_path_.clear();
        return false;
    }
    return true;
}

bool CandumpWriter::write(std::int64_t t_us, const char* iface, const fsmh_can::Frame& frame) {
    if (file_ == nullptr) {
        if (error_.empty()) {
            error_ = "candump log: write without open";
        }
        return false;
    }
    if (!error_.empty()) {
        return false;
    }
    char line[kCandumpLineMax + 1U];
    const int n = format_candump_line(line, kCandumpLineMax, t_us, iface, frame);
    if (n < 0) {
        error_ = path_ + ": line " + std::to_string(lines_ + 1U) +
                 ": frame cannot be written (negative time, bad interface name, id > 0x7FF or dlc > 8)";
        return false;
    }
    line[n] = '\n';
    const std::size_t len = static_cast<std::size_t>(n) + 1U;
    if (std::fwrite(line, 1U, len, file_) != len) {
        const int err = errno;
        error_ = tmp_path_ + ": write failed (" + std::strerror(err) + ")";
        return false;
    }
    ++lines_;
    return true;
}

bool CandumpWriter::close(std::string& error) {
    error.clear();
    if (file_ == nullptr) {
        error = error_.empty() ? std::string("candump log: close without open") : error_;
        return false;
    }
    bool ok = error_.empty();
    if (ok && (std::fflush(file_) != 0)) {
        const int err = errno;
        error_ = tmp_path_ + ": write failed (" + std::strerror(err) + ")";
        ok = false;
    }
    if (ok && (::fsync(::fileno(file_)) != 0) && (errno != EINVAL)) {
        const int err = errno;
        error_ = tmp_path_ + ": fsync failed (" + std::strerror(err) + ")";
        ok = false;
    }
    if ((std::fclose(file_) != 0) && ok) {
        const int err = errno;
        error_ = tmp_path_ + ": close failed (" + std::strerror(err) + ")";
        ok = false;
    }
    file_ = nullptr;
    if (ok && (std::rename(tmp_path_.c_str(), path_.c_str()) != 0)) {
        const int err = errno;
        error_ = path_ + ": cannot rename " + tmp_path_ + " (" + std::strerror(err) + ")";
        ok = false;
    }
    if (!ok) {
        (void)std::remove(tmp_path_.c_str());
        error = error_;
    }
    tmp_path_.clear();
    return ok;
}

void CandumpWriter::abandon() noexcept {
    if (file_ != nullptr) {
        (void)std::fclose(file_);
        file_ = nullptr;
        (void)std::remove(tmp_path_.c_str());
    }
    tmp_path_.clear();
}

// ------------------------------------------------------------- reading -------

bool read_candump_file(const std::string& path, std::vector<CandumpRecord>& out, std::string& error,
                       const CandumpReadOptions& options, std::size_t* skipped) {
    error.clear();
    if (skipped != nullptr) {
        *skipped = 0U;
    }
    std::FILE* f = std::fopen(path.c_str(), "r");
    if (f == nullptr) {
        const int err = errno;
        error = path + ": cannot open (" + std::strerror(err) + ")";
        return false;
    }
    std::string line;
    std::size_t line_no = 0U;
    bool ok = true;
    char chunk[512];
    bool at_eof = false;
    while (ok && !at_eof) {
        // Read one whole line (any length).
        line.clear();
        bool got = false;
        while (std::fgets(chunk, static_cast<int>(sizeof(chunk)), f) != nullptr) {
            got = true;
            line += chunk;
            if (!line.empty() && (line.back() == '\n')) {
                break;
            }
        }
        if (!got) {
            at_eof = true;
            break;
        }
        ++line_no;
        if (line.empty() || (line[0] != '(')) {
            continue;  // like canplayer: comments, blank lines, DROPCOUNT notes
        }
        CandumpRecord rec{};
        const CandumpParse r = parse_candump_line_ex(line.c_str(), rec.frame, rec.iface, sizeof(rec.iface));
        if (r == CandumpParse::ok) {
            rec.line = line_no;
            out.push_back(rec);
        } else if (options.skip_unsupported && candump_parse_is_unsupported(r)) {
            if (skipped != nullptr) {
                ++*skipped;
            }
        } else {
            error = path + ":" + std::to_string(line_no) + ": " + candump_parse_text(r);
            ok = false;
        }
    }
    if (ok && (std::ferror(f) != 0)) {
        const int err = errno;
        error = path + ": read error (" + std::strerror(err) + ")";
        ok = false;
    }
    (void)std::fclose(f);
    return ok;
}

bool read_candump_file(const std::string& path, std::vector<TimedFrame>& out, std::string& error) {
    std::vector<CandumpRecord> recs;
    const bool ok = read_candump_file(path, recs, error);
    out.reserve(out.size() + recs.size());
    for (const CandumpRecord& r : recs) {
        out.push_back(r.frame);
    }
    return ok;
}

}  // namespace fsmh_port
