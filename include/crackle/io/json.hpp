#pragma once
// summary.json: a flat object of a run's parameters and results, in insertion order, with
// round-trip numbers, written atomically (path.partial, then rename) so a crashed run never
// leaves something that looks like a finished summary. Plus a reader for exactly such files.
#include "crackle/io/file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <concepts>
#include <filesystem>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace crackle::io {

namespace detail {
inline std::string json_string(std::string_view s) {
    std::string out = "\"";
    for (unsigned char c : s) {
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            default:
                if (c < 0x20) out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
                else out += static_cast<char>(c);  // UTF-8 passes through unchanged
        }
    }
    return out + '"';
}
}  // namespace detail

class JsonSummary {
public:
    // Numbers (integers exactly, floating point shortest round-trip), bool, or text.
    // JSON has no NaN or infinity: a non-finite number is written as null and its key is
    // listed in nonfinite_keys(). Setting an existing key replaces the value in place.
    template <class T>
    JsonSummary& set(std::string_view key, const T& value) {
        using V = std::remove_cvref_t<T>;
        std::erase(nonfinite_, key);
        std::string text;
        if constexpr (std::same_as<V, bool>) {
            text = value ? "true" : "false";
        } else if constexpr (std::same_as<V, char>) {
            static_assert(!std::same_as<V, char>, "JsonSummary::set: pass a string, not a char");
        } else if constexpr (std::integral<V>) {
            text = fmt::format("{}", value);
        } else if constexpr (std::floating_point<V>) {
            if (std::isfinite(value)) {
                text = fmt::format("{}", static_cast<double>(value));
            } else {
                text = "null";
                nonfinite_.emplace_back(key);
            }
        } else if constexpr (std::convertible_to<const T&, std::string_view>) {
            text = detail::json_string(std::string_view(value));
        } else {
            static_assert(std::convertible_to<const T&, std::string_view>,
                          "JsonSummary::set: value must be a number, bool or string");
        }
        for (auto& [k, v] : entries_)
            if (k == key) {
                v = std::move(text);
                return *this;
            }
        entries_.emplace_back(std::string(key), std::move(text));
        return *this;
    }

    bool contains(std::string_view key) const {
        for (const auto& e : entries_)
            if (e.first == key) return true;
        return false;
    }
    std::size_t size() const { return entries_.size(); }
    const std::vector<std::string>& nonfinite_keys() const { return nonfinite_; }
    // Keys whose value may be null (not measured in every run); any other non-finite value makes
    // a summary that RunFolder::finish refuses to call complete.
    JsonSummary& may_be_empty(std::string_view key) {
        empty_ok_.emplace_back(key);
        return *this;
    }
    std::vector<std::string> undeclared_nonfinite_keys() const {
        std::vector<std::string> out;
        for (const auto& k : nonfinite_)
            if (std::find(empty_ok_.begin(), empty_ok_.end(), k) == empty_ok_.end()) out.push_back(k);
        return out;
    }

    std::string str() const {
        std::string out = "{";
        for (std::size_t i = 0; i < entries_.size(); ++i)
            out += fmt::format("{}\n  {}: {}", i ? "," : "", detail::json_string(entries_[i].first),
                               entries_[i].second);
        return out + "\n}\n";
    }

    void write(const std::filesystem::path& path) const { write_file_atomically(path, str()); }

private:
    std::vector<std::pair<std::string, std::string>> entries_;  // key, encoded value
    std::vector<std::string> nonfinite_;
    std::vector<std::string> empty_ok_;
};

namespace detail {
// Parser for flat objects only: nested objects or arrays are rejected with a message.
class FlatJsonParser {
public:
    FlatJsonParser(std::string_view text, std::string_view source) : s_(text), src_(source) {}

    struct Values {
        std::map<std::string, double> numbers;
        std::map<std::string, std::string> texts;
    };

    Values parse() {
        Values out;
        expect('{');
        if (peek() == '}') {
            ++i_;
            finish();
            return out;
        }
        for (;;) {
            std::string key = string();
            // A repeated key would silently take the last value: refused, naming it.
            if (out.numbers.contains(key) || out.texts.contains(key)) fail(fmt::format("duplicate key \"{}\"", key));
            expect(':');
            const char c = peek();
            if (c == '"') out.texts[key] = string();
            else if (c == '{' || c == '[') fail("nested objects and arrays are not supported");
            else if (word("true")) out.numbers[key] = 1.0;
            else if (word("false")) out.numbers[key] = 0.0;
            else if (word("null")) out.numbers[key] = std::numeric_limits<double>::quiet_NaN();
            else out.numbers[key] = number();
            const char sep = peek();
            ++i_;
            if (sep == '}') {
                finish();
                return out;
            }
            if (sep != ',') fail("expected ',' or '}'");
        }
    }

private:
    [[noreturn]] void fail(std::string_view why) const {
        throw std::runtime_error(fmt::format("read_flat_json '{}': {} at offset {}", src_, why, i_));
    }
    char peek() {
        while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) ++i_;
        return i_ < s_.size() ? s_[i_] : '\0';
    }
    void expect(char c) {
        if (peek() != c) fail(fmt::format("expected '{}'", c));
        ++i_;
    }
    bool word(std::string_view w) {
        if (s_.substr(i_, w.size()) != w) return false;
        i_ += w.size();
        return true;
    }
    void finish() {
        if (peek() != '\0') fail("trailing characters after the object");
    }
    double number() {
        const std::size_t start = i_;
        while (i_ < s_.size() && std::string_view("+-.0123456789eE").find(s_[i_]) != std::string_view::npos) ++i_;
        double v = 0.0;
        const auto [end, ec] = std::from_chars(s_.data() + start, s_.data() + i_, v);
        if (i_ == start || ec != std::errc() || end != s_.data() + i_) fail("expected a value");
        return v;
    }
    static void append_utf8(std::string& out, unsigned cp) {
        if (cp < 0x80) out += static_cast<char>(cp);
        else if (cp < 0x800) { out += static_cast<char>(0xC0 | (cp >> 6)); out += static_cast<char>(0x80 | (cp & 0x3F)); }
        else {
            out += static_cast<char>(0xE0 | (cp >> 12));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (cp & 0x3F));
        }
    }
    std::string string() {
        expect('"');
        std::string out;
        while (i_ < s_.size() && s_[i_] != '"') {
            char c = s_[i_++];
            if (c != '\\') { out += c; continue; }
            if (i_ >= s_.size()) break;
            c = s_[i_++];
            switch (c) {
                case 'n': out += '\n'; break;
                case 'r': out += '\r'; break;
                case 't': out += '\t'; break;
                case 'b': out += '\b'; break;
                case 'f': out += '\f'; break;
                case 'u': {
                    unsigned cp = 0;
                    const auto r = std::from_chars(s_.data() + i_, s_.data() + std::min(i_ + 4, s_.size()), cp, 16);
                    if (r.ec != std::errc() || r.ptr != s_.data() + i_ + 4) fail("bad \\u escape");
                    i_ += 4;
                    append_utf8(out, cp);  // surrogate pairs are not recombined (the writer never emits them)
                    break;
                }
                default: out += c;  // \" \\ \/
            }
        }
        if (i_ >= s_.size()) fail("unterminated string");
        ++i_;
        return out;
    }

    std::string_view s_;
    std::string_view src_;
    std::size_t i_ = 0;
};
}  // namespace detail

// Reads a flat JSON object as written by JsonSummary: numbers by key; true/false as 1/0,
// null (a non-finite number when written) as NaN; string values are skipped. Not a general
// JSON reader: nested objects and arrays throw std::runtime_error, as do malformed text and
// a repeated key.
inline std::map<std::string, double> parse_flat_json(std::string_view text, std::string_view source = "<text>") {
    return detail::FlatJsonParser(text, source).parse().numbers;
}

// The string values of the same kind of object (its numbers skipped), by key.
inline std::map<std::string, std::string> parse_flat_json_strings(std::string_view text,
                                                                  std::string_view source = "<text>") {
    return detail::FlatJsonParser(text, source).parse().texts;
}

inline std::map<std::string, double> read_flat_json(const std::filesystem::path& path) {
    const std::string text = read_text_file(path);
    return parse_flat_json(text, path.string());
}

}  // namespace crackle::io
