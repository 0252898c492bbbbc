#pragma once
// Streaming CSV time series (stress-strain curves, energies): one row per sample, flushed at
// once, so a long run that dies still leaves every row it computed on disk. No NaN or infinity
// reaches a table unnoticed: a non-finite value is refused (InvalidArgument naming the file,
// column and row) unless its column was declared as one that may be empty, where it is written
// as an empty field.
#include "crackle/core/error.hpp"
#include "crackle/io/file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <filesystem>
#include <iterator>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace crackle::io {

namespace detail {
// RFC 4180 quoting, only where a name needs it.
inline std::string csv_field(std::string_view s) {
    if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
    std::string out = "\"";
    for (char c : s) {
        if (c == '"') out += '"';
        out += c;
    }
    return out + '"';
}
}  // namespace detail

template <class T>
concept CsvNumber = std::is_arithmetic_v<T> && !std::same_as<T, bool> && !std::same_as<T, char>;

class CsvWriter {
public:
    // Creates (truncates) the file and writes the header line. Throws std::runtime_error
    // naming the path if it cannot be opened, InvalidArgument for no or duplicate columns and
    // for a name in `may_be_empty` that is not a column.
    CsvWriter(std::filesystem::path path, std::vector<std::string> columns, const std::vector<std::string>& may_be_empty = {})
        : path_(std::move(path)), columns_(std::move(columns)), may_be_empty_(columns_.size(), false) {
        for (const auto& name : may_be_empty) {
            const auto it = std::find(columns_.begin(), columns_.end(), name);
            if (it == columns_.end())
                throw InvalidArgument(fmt::format("CsvWriter '{}': '{}' may be empty, but is no column", path_.string(), name));
            may_be_empty_[static_cast<std::size_t>(it - columns_.begin())] = true;
        }
        if (columns_.empty())
            throw InvalidArgument(fmt::format("CsvWriter '{}': needs at least one column", path_.string()));
        std::set<std::string_view> seen;
        for (const auto& c : columns_)
            if (!seen.insert(c).second)
                throw InvalidArgument(fmt::format("CsvWriter '{}': duplicate column '{}'", path_.string(), c));
        file_ = open_for_writing(path_);
        line_.clear();
        for (std::size_t i = 0; i < columns_.size(); ++i) {
            if (i) line_.push_back(',');
            const std::string f = detail::csv_field(columns_[i]);
            line_.append(f.data(), f.data() + f.size());
        }
        emit(false);
    }

    // One row of doubles, shortest round-trip text (std::stod gives back the same bits).
    void row(std::span<const double> values) {
        check_width(values.size());
        line_.clear();
        for (std::size_t i = 0; i < values.size(); ++i) {
            if (i) line_.push_back(',');
            put(i, values[i]);
        }
        emit();
    }

    // row(step, strain, stress): integers are written as integers, floats round-trip.
    template <CsvNumber... T>
        requires(sizeof...(T) > 0)
    void row(T... values) {
        check_width(sizeof...(T));
        line_.clear();
        std::size_t i = 0;
        auto put_next = [&](auto v) {
            if (i) line_.push_back(',');
            put(i++, v);
        };
        (put_next(values), ...);
        emit();
    }

    const std::filesystem::path& path() const { return path_; }
    const std::vector<std::string>& columns() const { return columns_; }
    std::size_t rows_written() const { return rows_; }

private:
    template <CsvNumber T>
    void put(std::size_t column, T v) {
        if constexpr (std::is_floating_point_v<T>) {
            if (!std::isfinite(v)) {
                if (may_be_empty_[column]) return;
                throw InvalidArgument(fmt::format("CsvWriter '{}': column '{}' of row {} is {}, and the column may not be "
                                                  "empty", path_.string(), columns_[column], rows_ + 1, v));
            }
        }
        fmt::format_to(std::back_inserter(line_), "{}", v);
    }
    void check_width(std::size_t n) const {
        if (n != columns_.size())
            throw InvalidArgument(fmt::format("CsvWriter '{}': row has {} values but the header has {} columns",
                                              path_.string(), n, columns_.size()));
    }
    // Flush per row: the cost is negligible next to the steps between samples.
    void emit(bool data_row = true) {
        line_.push_back('\n');
        write_all(file_.get(), std::string_view(line_.data(), line_.size()), path_);
        errno = 0;
        if (std::fflush(file_.get()) != 0) throw_io_error("flush", path_, errno);
        if (data_row) ++rows_;
    }

    std::filesystem::path path_;
    std::vector<std::string> columns_;
    std::vector<bool> may_be_empty_;
    FilePtr file_;
    fmt::memory_buffer line_;
    std::size_t rows_ = 0;  // data rows, not counting the header
};

}  // namespace crackle::io
