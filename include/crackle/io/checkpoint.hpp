#pragma once
// Checkpoint files: the whole state of a run, so that a killed run continues where it was and
// ends bit-identical to one that never stopped (Model::save_state, run_load_test).
//
// File layout: 8 bytes magic "CRKCKPT\n", u32 format version, u64 payload size, u64 FNV-1a
// (64-bit) of the payload, the payload. Written atomically (temp + rename), so a kill during a
// write leaves the previous checkpoint whole. Numbers are stored in the machine's own byte
// order: a checkpoint is for resuming on the machine (or kind of machine) that wrote it.
//
// ByteWriter / ByteReader carry the payload: trivially copyable values as their bytes, vectors
// and strings with a count first. A reader that runs off the end, or a tag that does not
// match, throws CheckpointError saying what it expected.
#include "crackle/core/vector.hpp"
#include "crackle/io/file.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <string>
#include <concepts>
#include <string_view>
#include <type_traits>
#include <vector>

namespace crackle::io {

class CheckpointError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

inline constexpr std::uint32_t checkpoint_version = 1;
inline constexpr char checkpoint_magic[8] = {'C', 'R', 'K', 'C', 'K', 'P', 'T', '\n'};

inline std::uint64_t fnv1a64(std::string_view bytes) {
    std::uint64_t h = 14695981039346656037ull;
    for (const char c : bytes) {
        h ^= static_cast<unsigned char>(c);
        h *= 1099511628211ull;
    }
    return h;
}

// Values stored as their bytes: trivially copyable ones, and fixed-size Eigen vectors (a plain
// array of doubles that Eigen does not declare trivially copyable), copied through data().
template <class T>
concept EigenFixed = requires(T v) {
    { v.data() } -> std::convertible_to<const double*>;
    requires sizeof(T) == static_cast<std::size_t>(T::SizeAtCompileTime) * sizeof(double);
};
template <class T>
concept Bytewise = std::is_trivially_copyable_v<T> || EigenFixed<T>;

namespace detail {
template <class T>
const char* bytes_of(const T* v) {
    if constexpr (EigenFixed<T>) return reinterpret_cast<const char*>(v->data());
    else return reinterpret_cast<const char*>(v);
}
template <class T>
char* bytes_of(T* v) {
    if constexpr (EigenFixed<T>) return reinterpret_cast<char*>(v->data());
    else return reinterpret_cast<char*>(v);
}

// A struct's padding bytes hold whatever its last copy left there, so two runs that computed the
// same values wrote different files (and checksums). Written values have their padding zeroed,
// where the compiler can say where it is; numbers and Eigen vectors have none.
template <class T>
inline constexpr bool may_have_padding = std::is_class_v<T> && !EigenFixed<T>;

template <class T>
void clear_padding_of_appended(std::string& bytes, std::size_t count) {
#if defined(__has_builtin)
#if __has_builtin(__builtin_clear_padding)
    if constexpr (may_have_padding<T>) {
        char* at = bytes.data() + (bytes.size() - count * sizeof(T));
        for (std::size_t k = 0; k < count; ++k, at += sizeof(T)) {
            alignas(T) unsigned char copy[sizeof(T)];  // T need not be default-constructible
            std::memcpy(copy, at, sizeof(T));
            __builtin_clear_padding(std::launder(reinterpret_cast<T*>(copy)));
            std::memcpy(at, copy, sizeof(T));
        }
    }
#endif
#endif
    (void)bytes, (void)count;
}
}  // namespace detail

class ByteWriter {
public:
    template <Bytewise T>
    void put(const T& v) {
        bytes_.append(detail::bytes_of(&v), sizeof(T));
        detail::clear_padding_of_appended<T>(bytes_, 1);
    }
    void put(const std::string& s) {
        put(static_cast<std::uint64_t>(s.size()));
        bytes_.append(s);
    }
    template <class T>
    void put(const std::vector<T>& v) {
        put(static_cast<std::uint64_t>(v.size()));
        if constexpr (Bytewise<T>) {
            if (!v.empty()) {
                bytes_.append(detail::bytes_of(v.data()), v.size() * sizeof(T));
                detail::clear_padding_of_appended<T>(bytes_, v.size());
            }
        } else
            for (const auto& x : v) put(x);
    }
    // A section name: the reader checks it, so a misaligned or foreign payload is caught early.
    void tag(std::string_view t) { put(std::string(t)); }
    const std::string& bytes() const { return bytes_; }

private:
    std::string bytes_;
};

class ByteReader {
public:
    explicit ByteReader(std::string bytes, std::string source = "checkpoint")
        : bytes_(std::move(bytes)), source_(std::move(source)) {}

    template <Bytewise T>
    void get(T& v) {
        need(sizeof(T), "a value");
        std::memcpy(detail::bytes_of(&v), bytes_.data() + pos_, sizeof(T));
        pos_ += sizeof(T);
    }
    void get(std::string& s) {
        const auto n = count(1);
        s.assign(bytes_.data() + pos_, n);
        pos_ += n;
    }
    template <class T>
    void get(std::vector<T>& v) {
        const auto n = count(Bytewise<T> ? sizeof(T) : 1);
        v.resize(n);
        if constexpr (Bytewise<T>) {
            if (n > 0) std::memcpy(detail::bytes_of(v.data()), bytes_.data() + pos_, n * sizeof(T));
            pos_ += n * sizeof(T);
        } else {
            for (auto& x : v) get(x);
        }
    }
    template <class T>
    T take() {
        T v{};
        get(v);
        return v;
    }
    void expect_tag(std::string_view t) {
        std::string s;
        get(s);
        if (s != t) throw CheckpointError(fmt::format("{}: expected section '{}', found '{}'", source_, t, s));
    }
    void expect_end() const {
        if (pos_ != bytes_.size())
            throw CheckpointError(fmt::format("{}: {} bytes left over after the last section", source_, bytes_.size() - pos_));
    }
    const std::string& source() const { return source_; }

private:
    std::size_t count(std::size_t item) {
        std::uint64_t n = 0;
        get(n);
        if (n > (bytes_.size() - pos_) / item) need(n * item, "a list");
        return static_cast<std::size_t>(n);
    }
    void need(std::size_t n, std::string_view what) const {
        if (n > bytes_.size() - pos_)
            throw CheckpointError(fmt::format("{}: truncated: {} needs {} bytes at offset {}, {} are left", source_,
                                              what, n, pos_, bytes_.size() - pos_));
    }
    std::string bytes_;
    std::string source_;
    std::size_t pos_ = 0;
};

// Writes header + payload to `path` atomically.
inline void write_checkpoint(const std::filesystem::path& path, const ByteWriter& payload) {
    ByteWriter head;
    for (const char c : checkpoint_magic) head.put(c);
    head.put(checkpoint_version);
    head.put(static_cast<std::uint64_t>(payload.bytes().size()));
    head.put(fnv1a64(payload.bytes()));
    write_file_atomically(path, head.bytes() + payload.bytes());
}

// Reads and verifies a checkpoint; the reader holds its payload. Every refusal names the file.
inline ByteReader read_checkpoint(const std::filesystem::path& path) {
    const std::string where = fmt::format("checkpoint '{}'", path.string());
    if (!std::filesystem::exists(path)) throw CheckpointError(fmt::format("{}: no such file", where));
    const std::string all = read_text_file(path);
    constexpr std::size_t head = sizeof checkpoint_magic + sizeof(std::uint32_t) + 2 * sizeof(std::uint64_t);
    if (all.size() < head || std::memcmp(all.data(), checkpoint_magic, sizeof checkpoint_magic) != 0)
        throw CheckpointError(fmt::format("{}: not a crackle checkpoint (no CRKCKPT header)", where));
    ByteReader h(all.substr(sizeof checkpoint_magic, head - sizeof checkpoint_magic), where);
    const auto version = h.take<std::uint32_t>();
    const auto size = h.take<std::uint64_t>();
    const auto sum = h.take<std::uint64_t>();
    if (version != checkpoint_version)
        throw CheckpointError(fmt::format("{}: format version {}, this program reads version {}; resume it with "
                                          "the program that wrote it, or start the run again",
                                          where, version, checkpoint_version));
    if (size != all.size() - head)
        throw CheckpointError(fmt::format("{}: the header promises {} bytes of state, the file holds {} (truncated "
                                          "or appended to)", where, size, all.size() - head));
    std::string payload = all.substr(head);
    if (fnv1a64(payload) != sum)
        throw CheckpointError(fmt::format("{}: checksum mismatch (stored {:016x}, computed {:016x}): the file is "
                                          "corrupted; refusing to resume from it", where, sum, fnv1a64(payload)));
    return ByteReader(std::move(payload), where);
}

}  // namespace crackle::io
