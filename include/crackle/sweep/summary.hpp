#pragma once
// Reading a case's summary.json for the sweep: a flat JSON object whose "complete" is true
// marks a finished case; anything else (no file, complete absent or false, unparsable, not
// flat) is unfinished, with the reason. Values keep the text they were written with (numbers
// are not reformatted), so table.csv repeats them as written.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace crackle::sweep {

struct Summary {
    bool complete = false;
    std::string problem;  // why the case counts as unfinished (empty when complete)
    // Keys in file order with their value as text: numbers as written, strings unquoted,
    // true/false, null.
    std::vector<std::pair<std::string, std::string>> values;
};

namespace detail {
// SAX handler that takes a flat object only; number_float hands over the number's own text.
class FlatSummarySax : public nlohmann::json_sax<nlohmann::json> {
public:
    explicit FlatSummarySax(Summary& out) : out_(out) {}

    bool null() override { return value("null"); }
    bool boolean(bool v) override {
        if (depth_ == 1 && key_ == "complete") complete_seen_ = v;
        return value(v ? "true" : "false");
    }
    bool number_integer(number_integer_t v) override { return value(std::to_string(v)); }
    bool number_unsigned(number_unsigned_t v) override { return value(std::to_string(v)); }
    bool number_float(number_float_t, const string_t& s) override { return value(s); }
    bool string(string_t& v) override { return value(v); }
    bool binary(binary_t&) override { return nested(); }
    bool start_object(std::size_t) override {
        if (depth_ != 0) return nested();
        depth_ = 1;
        return true;
    }
    bool key(string_t& k) override {
        key_ = k;
        return true;
    }
    bool end_object() override {
        depth_ = 0;
        return true;
    }
    bool start_array(std::size_t) override { return nested(); }
    bool end_array() override { return nested(); }
    bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& e) override {
        error_ = "unparsable at byte " + std::to_string(position) + " (" + e.what() + ")";
        return false;
    }

    bool complete() const { return complete_seen_; }
    const std::string& error() const { return error_; }

private:
    bool value(std::string text) {
        if (depth_ != 1) {
            error_ = "not a JSON object";
            return false;
        }
        out_.values.emplace_back(key_, std::move(text));
        return true;
    }
    bool nested() {
        error_ = "not flat: nested objects or arrays (key '" + key_ + "')";
        return false;
    }

    Summary& out_;
    int depth_ = 0;
    std::string key_;
    bool complete_seen_ = false;
    std::string error_;
};
}  // namespace detail

// Parses summary text; an unfinished summary says why in `problem`.
inline Summary parse_summary(const std::string& text) {
    Summary s;
    detail::FlatSummarySax sax(s);
    const bool ok = nlohmann::json::sax_parse(text, &sax);
    if (!ok) {
        s.values.clear();
        s.problem = sax.error().empty() ? std::string("unparsable") : sax.error();
        return s;
    }
    s.complete = sax.complete();
    if (!s.complete) s.problem = "\"complete\": true is missing";
    return s;
}

// A complete summary with null for a key not in `may_be_empty` is unfinished: no table of NaN
// from a case that said it was complete.
inline Summary read_summary(const std::filesystem::path& case_dir, const std::vector<std::string>& may_be_empty = {}) {
    const auto path = case_dir / "summary.json";
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        Summary s;
        s.problem = "no summary.json";
        return s;
    }
    std::ostringstream text;
    text << in.rdbuf();
    Summary s = parse_summary(text.str());
    if (s.complete)
        for (const auto& [key, value] : s.values)
            if (value == "null" && std::find(may_be_empty.begin(), may_be_empty.end(), key) == may_be_empty.end()) {
                s.complete = false;
                s.problem = "its summary.json has no finite value for '" + key + "'";
                break;
            }
    return s;
}

}  // namespace crackle::sweep
