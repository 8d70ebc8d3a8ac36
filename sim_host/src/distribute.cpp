// fsmh-sim — process groups, shard files and their merge (see distribute.hpp).
#include "fsmh_sim/distribute.hpp"

#include <dirent.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>

#include "fnv.hpp"

namespace fsmh_sim {

namespace {

constexpr char kMagic[8] = {'F', 'S', 'M', 'H', 'S', 'H', 'R', 'D'};
constexpr char kEndMagic[8] = {'F', 'S', 'M', 'H', 'E', 'N', 'D', '\0'};
constexpr std::uint32_t kVersion = 1U;
constexpr std::uint32_t kMaxShards = 100000U;
constexpr std::uint64_t kMaxText = 1U << 20U;  ///< a command line or argument longer than 1 MiB is damage

void put_u64(std::string& out, std::uint64_t v, unsigned bytes = 8U) {
    for (unsigned b = 0; b < bytes; ++b) {
        out.push_back(static_cast<char>((v >> (8U * b)) & 0xFFU));
    }
}

void put_text(std::string& out, const std::string& s) {
    put_u64(out, s.size());
    out += s;
}

/// Reads little-endian fields from a file, remembering the first failure.
class FileIn {
public:
    explicit FileIn(std::ifstream& f) : f_(f) {}
    bool ok() const { return ok_; }
    std::uint64_t u(unsigned bytes) {
        unsigned char b[8] = {};
        if (!ok_ || !f_.read(reinterpret_cast<char*>(b), static_cast<std::streamsize>(bytes))) {
            ok_ = false;
            return 0U;
        }
        std::uint64_t v = 0;
        for (unsigned k = 0; k < bytes; ++k) {
            v |= static_cast<std::uint64_t>(b[k]) << (8U * k);
        }
        return v;
    }
    std::string text() {
        const std::uint64_t n = u(8U);
        if (!ok_ || n > kMaxText) {
            ok_ = false;
            return {};
        }
        std::string s(static_cast<std::size_t>(n), '\0');
        if (n > 0U && !f_.read(&s[0], static_cast<std::streamsize>(n))) {
            ok_ = false;
        }
        return s;
    }

private:
    std::ifstream& f_;
    bool ok_ = true;
};

bool parse_count(const std::string& text, std::uint64_t& out) {
    if (text.empty() || text.size() > 9U || text.find_first_not_of("0123456789") != std::string::npos) {
        return false;
    }
    out = std::strtoull(text.c_str(), nullptr, 10);
    return true;
}

}  // namespace

Partition GroupExchange::partition() const {
    return {static_cast<std::uint32_t>(group_.rank()), static_cast<std::uint32_t>(group_.size())};
}

bool GroupExchange::exchange(std::size_t /*setting*/, const SweepRequest& request, SweepResult& result,
                             std::string& error) {
    std::vector<std::string> all;
    if (!group_.gather(encode_results(request, result, partition()), all, error)) {
        return false;
    }
    if (group_.rank() != 0) {
        return true;
    }
    for (std::size_t r = 1; r < all.size(); ++r) {
        const Partition theirs{static_cast<std::uint32_t>(r), static_cast<std::uint32_t>(group_.size())};
        std::string why;
        if (!decode_results(all[r], request, theirs, result, why)) {
            error = "rank " + std::to_string(r) + " " + why;
            return false;
        }
    }
    return true;
}

bool parse_shard(const std::string& text, Partition& partition, std::string& error) {
    const std::size_t slash = text.find('/');
    std::uint64_t k = 0;
    std::uint64_t n = 0;
    if (slash == std::string::npos || !parse_count(text.substr(0, slash), k) || !parse_count(text.substr(slash + 1), n) ||
        k < 1U || n < 1U || k > n || n > kMaxShards) {
        error = "--shard needs K/N with 1 <= K <= N <= " + std::to_string(kMaxShards) + " (e.g. 2/3), not '" + text + "'";
        return false;
    }
    partition.index = static_cast<std::uint32_t>(k - 1U);
    partition.count = static_cast<std::uint32_t>(n);
    return true;
}

std::string shard_file_name(Partition partition) {
    return "shard-" + std::to_string(partition.index + 1U) + "-of-" + std::to_string(partition.count) + ".bin";
}

bool ShardExchange::exchange(std::size_t /*setting*/, const SweepRequest& request, SweepResult& result,
                             std::string& /*error*/) {
    blocks_.push_back(encode_results(request, result, partition_));
    return true;
}

bool ShardExchange::write(const std::string& path, const ShardHeader& header, std::string& error) const {
    std::string out(kMagic, sizeof(kMagic));
    put_u64(out, kVersion, 4U);
    put_u64(out, header.partition.index, 4U);
    put_u64(out, header.partition.count, 4U);
    put_u64(out, header.fingerprint);
    put_text(out, header.command);
    put_u64(out, header.args.size(), 4U);
    for (const std::string& a : header.args) {
        put_text(out, a);
    }
    put_u64(out, blocks_.size());
    for (const std::string& b : blocks_) {
        put_u64(out, b.size());
        out += b;
    }
    Fnv64 h;
    h.bytes(out.data(), out.size());
    put_u64(out, h.value());
    out.append(kEndMagic, sizeof(kEndMagic));
    return write_file_atomic(path, out, error);
}

bool ShardReader::open(const std::string& path, std::string& error) {
    path_ = path;
    header_ = ShardHeader{};
    offsets_.clear();
    lengths_.clear();
    std::ifstream f(path, std::ios::binary);
    if (!f) {
        error = "cannot read " + path;
        return false;
    }
    f.seekg(0, std::ios::end);
    const auto size = static_cast<std::uint64_t>(f.tellg());
    const std::string damaged = path + " is incomplete or damaged (";
    if (size < sizeof(kMagic) + 16U) {
        error = damaged + std::to_string(size) + " bytes): rerun that shard";
        return false;
    }
    // The trailer first: the checksum of everything before it, then the end marker.
    char trailer[16];
    f.seekg(static_cast<std::streamoff>(size - 16U));
    f.read(trailer, sizeof(trailer));
    if (!f || std::memcmp(trailer + 8, kEndMagic, sizeof(kEndMagic)) != 0) {
        error = damaged + "no end marker): rerun that shard";
        return false;
    }
    std::uint64_t stored = 0;
    for (unsigned b = 0; b < 8U; ++b) {
        stored |= static_cast<std::uint64_t>(static_cast<unsigned char>(trailer[b])) << (8U * b);
    }
    Fnv64 h;
    f.seekg(0);
    std::string chunk(1U << 20U, '\0');
    std::uint64_t left = size - 16U;
    while (left > 0U) {
        const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(left, chunk.size()));
        if (!f.read(&chunk[0], static_cast<std::streamsize>(n))) {
            error = damaged + "read failed): rerun that shard";
            return false;
        }
        h.bytes(chunk.data(), n);
        left -= n;
    }
    if (h.value() != stored) {
        error = damaged + "checksum mismatch): rerun that shard";
        return false;
    }
    // The structure.
    f.clear();
    f.seekg(0);
    char magic[8];
    f.read(magic, sizeof(magic));
    if (!f || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) {
        error = path + " is not an fsmh-sim shard file";
        return false;
    }
    FileIn in(f);
    const std::uint64_t version = in.u(4U);
    header_.partition.index = static_cast<std::uint32_t>(in.u(4U));
    header_.partition.count = static_cast<std::uint32_t>(in.u(4U));
    header_.fingerprint = in.u(8U);
    header_.command = in.text();
    const std::uint64_t nargs = in.u(4U);
    for (std::uint64_t k = 0; in.ok() && k < nargs && k < kMaxText; ++k) {
        header_.args.push_back(in.text());
    }
    header_.settings = in.u(8U);
    if (!in.ok() || version != kVersion || header_.partition.count < 1U || header_.partition.count > kMaxShards ||
        header_.partition.index >= header_.partition.count || header_.settings > kMaxSettings) {
        error = damaged + "bad header" + (version != kVersion ? ", format version " + std::to_string(version) : "") +
                "): rerun that shard";
        return false;
    }
    auto at = static_cast<std::uint64_t>(f.tellg());
    for (std::uint64_t s = 0; s < header_.settings; ++s) {
        f.seekg(static_cast<std::streamoff>(at));
        const std::uint64_t len = in.u(8U);
        if (!in.ok() || at + 8U + len > size - 16U) {
            error = damaged + "setting " + std::to_string(s) + " runs past the end): rerun that shard";
            return false;
        }
        offsets_.push_back(at + 8U);
        lengths_.push_back(len);
        at += 8U + len;
    }
    if (at != size - 16U) {
        error = damaged + "extra bytes after the last setting): rerun that shard";
        return false;
    }
    return true;
}

bool ShardReader::block(std::size_t setting, std::string& bytes, std::string& error) const {
    if (setting >= offsets_.size()) {
        error = path_ + " has no setting " + std::to_string(setting);
        return false;
    }
    std::ifstream f(path_, std::ios::binary);
    bytes.assign(static_cast<std::size_t>(lengths_[setting]), '\0');
    f.seekg(static_cast<std::streamoff>(offsets_[setting]));
    if (!f || (!bytes.empty() && !f.read(&bytes[0], static_cast<std::streamsize>(bytes.size())))) {
        error = "cannot read " + path_ + " (changed since it was checked?)";
        return false;
    }
    return true;
}

bool open_shards(const std::vector<std::string>& dirs, std::vector<ShardReader>& shards, std::string& error) {
    std::vector<std::string> paths;
    for (const std::string& dir : dirs) {
        DIR* d = ::opendir(dir.c_str());
        if (d == nullptr) {
            error = "cannot read the directory '" + dir + "'";
            return false;
        }
        for (const dirent* e = ::readdir(d); e != nullptr; e = ::readdir(d)) {
            const std::string name = e->d_name;
            // shard-K-of-N.bin exactly; write_file_atomic's shard-K-of-N.bin.tmp.PID of a killed shard is not one.
            if (name.rfind("shard-", 0) == 0 && name.size() > 4U && name.compare(name.size() - 4U, 4U, ".bin") == 0) {
                paths.push_back(dir + "/" + name);
            }
        }
        ::closedir(d);
    }
    std::sort(paths.begin(), paths.end());
    if (paths.empty()) {
        std::string where;
        for (const std::string& dir : dirs) {
            where += (where.empty() ? "" : ", ") + dir;
        }
        error = "no shard files (shard-K-of-N.bin) in " + where + ": run the shards with --shard K/N --out DIR first";
        return false;
    }
    shards.clear();
    std::map<std::uint32_t, std::size_t> seen;
    for (const std::string& p : paths) {
        ShardReader r;
        if (!r.open(p, error)) {
            return false;
        }
        const ShardHeader& h = r.header();
        const std::string expected_name = shard_file_name(h.partition);
        if (p.size() < expected_name.size() || p.compare(p.size() - expected_name.size(), expected_name.size(),
                                                         expected_name) != 0) {
            error = p + " holds shard " + std::to_string(h.partition.index + 1U) + " of " +
                    std::to_string(h.partition.count) + ": renamed? (expected the name " + expected_name + ")";
            return false;
        }
        if (!shards.empty()) {
            const ShardHeader& first = shards.front().header();
            if (h.partition.count != first.partition.count) {
                error = p + " is one of " + std::to_string(h.partition.count) + " shards, " + shards.front().path() +
                        " one of " + std::to_string(first.partition.count) + ": shards of different runs";
                return false;
            }
            if (h.fingerprint != first.fingerprint || h.command != first.command || h.args != first.args) {
                error = p + " belongs to another study than " + shards.front().path() +
                        " (different command, arguments or cases)";
                return false;
            }
        }
        if (seen.count(h.partition.index) != 0U) {
            error = "shard " + std::to_string(h.partition.index + 1U) + " of " + std::to_string(h.partition.count) +
                    " is there twice: " + shards[seen[h.partition.index]].path() + " and " + p;
            return false;
        }
        seen[h.partition.index] = shards.size();
        shards.push_back(r);
    }
    const std::uint32_t count = shards.front().header().partition.count;
    for (std::uint32_t k = 0; k < count; ++k) {
        if (seen.count(k) == 0U) {
            const std::string name = shard_file_name({k, count});
            error = "shard " + std::to_string(k + 1U) + " of " + std::to_string(count) + " is missing: no " + name +
                    " (a shard that was killed or failed leaves none; rerun it with --shard " + std::to_string(k + 1U) +
                    "/" + std::to_string(count) + ")";
            return false;
        }
    }
    std::sort(shards.begin(), shards.end(), [](const ShardReader& a, const ShardReader& b) {
        return a.header().partition.index < b.header().partition.index;
    });
    return true;
}

bool merge_shards(const Study& study, const std::vector<ShardReader>& shards, StudyWriter& writer,
                  std::string& error) {
    if (shards.empty()) {
        error = "no shards";
        return false;
    }
    const std::uint64_t fingerprint = study_fingerprint(study);
    const std::size_t settings = setting_count(study);
    for (const ShardReader& r : shards) {
        if (r.header().fingerprint != fingerprint) {
            error = r.path() + " was run on another study than its arguments give now (the case file changed?)";
            return false;
        }
        if (r.header().settings != settings) {
            error = r.path() + " holds " + std::to_string(r.header().settings) + " settings, the study has " +
                    std::to_string(settings);
            return false;
        }
    }
    for (std::size_t s = 0; s < settings; ++s) {
        const SweepRequest req = setting_request(study, s);
        SweepResult result;
        result.results.assign(req.models.size(), CaseResults(req.cases.size()));
        for (const ShardReader& r : shards) {
            std::string bytes;
            std::string why;
            if (!r.block(s, bytes, error)) {
                return false;
            }
            if (!decode_results(bytes, req, r.header().partition, result, why)) {
                error = r.path() + " setting " + std::to_string(s) + " " + why;
                return false;
            }
        }
        if (!writer.add(s, req, result, error)) {
            return false;
        }
    }
    return true;
}

}  // namespace fsmh_sim
