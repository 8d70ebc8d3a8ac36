// fsmh — can-utils log files ("candump -L" / "candump -l" / canplayer format).
//
// One frame per line, exactly as can-utils' candump writes it:
//
//   (1700000000.123456) vcan0 123#DEADBEEF
//   (0000000001.000000) can0 7FF#
//
// i.e. printf("(%010llu.%06llu) %s %03X#%02X%02X...") with the seconds zero-
// padded to at least 10 digits, exactly 6 digits of microseconds, uppercase
// hex, no separators. fsmh uses classical frames with 11-bit identifiers only.
//
// Parsing accepts what can-utils itself writes or accepts for such frames:
// one or more blanks between the fields, lowercase hex, '.' between data bytes
// ("123#DE.AD"), a trailing "\n" / "\r\n", and the " R" / " T" direction mark
// of "candump -L -x". It rejects, with a reason:
//   malformed lines (missing/bad timestamp, missing interface, bad hex, odd
//   number of data digits, more than 8 data bytes, junk after the frame),
//   and unsupported frames: extended (8-digit) identifiers, error frames,
//   remote (RTR) frames, CAN FD / XL ("##"), classical frames with a raw DLC
//   above 8 ("_9" suffix).
//
// parse_candump_line / format_candump_line allocate nothing. CandumpWriter and
// read_candump_file are host-side (standard library, files).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "fsmh_can/frame.hpp"
#include "fsmh_port/bus.hpp"

namespace fsmh_port {

/// Longest line format_candump_line can produce, plus the terminating NUL:
/// "(" + 19-digit seconds + "." + 6 + ") " + 15-char iface + " " + "7FF#" + 16 + NUL.
constexpr std::size_t kCandumpLineMax = 72U;
/// Longest interface name (Linux IFNAMSIZ - 1).
constexpr std::size_t kCandumpIfaceMax = 15U;

enum class CandumpParse : std::uint8_t {
    ok = 0,
    // malformed
    not_a_frame_line,     ///< empty, or does not start with '('
    bad_timestamp,        ///< not "(SECONDS.UUUUUU)" with digits and exactly 6 decimals
    timestamp_range,      ///< seconds too large for int64 nanoseconds
    missing_interface,
    interface_too_long,   ///< longer than 15 characters or than the caller's buffer
    missing_frame,
    bad_identifier,       ///< not 3 (or 8) hex digits followed by '#', or above 0x7FF
    bad_data,             ///< non-hex digit or odd number of digits
    too_much_data,        ///< more than 8 data bytes in a classical frame
    trailing_garbage,     ///< something other than " R"/" T" after the frame
    // valid can-utils lines that fsmh does not support
    extended_frame,       ///< 29-bit identifier (8 hex digits)
    error_frame,          ///< CAN_ERR_FLAG set in an 8-digit identifier
    remote_frame,         ///< RTR ("123#R")
    fd_frame,             ///< CAN FD "123##<flags><data>" (or CAN XL)
    raw_dlc,              ///< classical frame with DLC 9..15 ("123#1122334455667788_9")
};

/// One line of text for a parse result ("extended (29-bit) identifier not supported").
const char* candump_parse_text(CandumpParse r) noexcept;

/// True for the valid-but-unsupported kinds (extended, error, RTR, FD, raw DLC).
bool candump_parse_is_unsupported(CandumpParse r) noexcept;

/// Parse one line. `out.rx_time_ns` = log time in ns (seconds*1e9 + usec*1000),
/// `out.frame` = the frame (unused data bytes and reserved zeroed). The
/// interface name is copied into `iface` (NUL-terminated) when iface != nullptr
/// and iface_len > 0; a name that does not fit is an error.
CandumpParse parse_candump_line_ex(const char* line, TimedFrame& out, char* iface, std::size_t iface_len) noexcept;

/// As parse_candump_line_ex, true on success. `reason` (if given) receives a
/// static one-line text on failure.
bool parse_candump_line(const char* line, TimedFrame& out, char* iface, std::size_t iface_len,
                        const char** reason = nullptr) noexcept;

/// Format one line, without a newline, NUL-terminated. Returns the number of
/// characters written (excluding the NUL), or -1 when the buffer is too small
/// (kCandumpLineMax always suffices), t_us < 0, the interface name is empty,
/// longer than 15 characters or contains a blank, or the frame is not a
/// classical standard frame (id > 0x7FF, dlc > 8).
int format_candump_line(char* buf, std::size_t len, std::int64_t t_us, const char* iface,
                        const fsmh_can::Frame& frame) noexcept;

/// Writes a log file atomically: lines go to PATH.tmp.PID; close() flushes,
/// syncs and renames it to PATH. If close() is not reached or fails (or
/// abandon() is called), the temporary file is removed: never a half file.
class CandumpWriter {
public:
    CandumpWriter() = default;
    ~CandumpWriter();
    CandumpWriter(const CandumpWriter&) = delete;
    CandumpWriter& operator=(const CandumpWriter&) = delete;

    bool open(const std::string& path, std::string& error);
    /// Append one line. False on error (bad frame/iface or I/O); the error is
    /// kept and reported again by close(), which then removes the temp file.
    bool write(std::int64_t t_us, const char* iface, const fsmh_can::Frame& frame);
    /// Convenience: time from tf.rx_time_ns (ns -> us, truncated).
    bool write(const TimedFrame& tf, const char* iface) { return write(tf.rx_time_ns / 1000, iface, tf.frame); }
    /// Finish: flush, fsync, rename to the final path. False (with `error`) if
    /// anything failed since open(); the temporary file is removed then.
    bool close(std::string& error);
    /// Drop the temporary file without producing the final one.
    void abandon() noexcept;

    bool is_open() const noexcept { return file_ != nullptr; }
    std::size_t lines() const noexcept { return lines_; }
    const std::string& temp_path() const noexcept { return tmp_path_; }

private:
    std::FILE* file_{nullptr};
    std::string path_;
    std::string tmp_path_;
    std::string error_;
    std::size_t lines_{0U};
};

/// One frame of a log with where it came from.
struct CandumpRecord {
    TimedFrame frame;
    char iface[kCandumpIfaceMax + 1U];
    std::size_t line;  ///< 1-based line number in the file
};

struct CandumpReadOptions {
    /// Skip (and count) extended/error/RTR/FD/raw-DLC lines instead of failing.
    bool skip_unsupported{false};
};

/// Read a whole log. Like canplayer, lines that do not start with '(' (blank
/// lines, comments, candump's "DROPCOUNT" notes) are ignored; any other line
/// must parse. On failure returns false with `error` = "PATH:LINE: reason"
/// (or "PATH: cannot open (No such file or directory)"); `out` then holds the
/// frames read before the bad line. `skipped` (optional) counts the lines
/// skipped by options.skip_unsupported.
bool read_candump_file(const std::string& path, std::vector<CandumpRecord>& out, std::string& error,
                       const CandumpReadOptions& options = CandumpReadOptions{}, std::size_t* skipped = nullptr);

/// Frames only (interface names dropped).
bool read_candump_file(const std::string& path, std::vector<TimedFrame>& out, std::string& error);

}  // namespace fsmh_port
