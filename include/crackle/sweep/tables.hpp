#pragma once
// The sweep's combined outputs, written by one process (rank 0) from the per-case results:
//   table.csv          case + summary values, one row per case in the sweep's order. It holds
//                      nothing that depends on how the sweep ran (workers, ranks, resumed),
//                      so it is the same bytes every way; failed cases have empty values.
//   timings.csv        case, state, the runner's wall time, and the volatile summary keys.
//   failures.csv       case, exit code, signal, error, log path of each failed case.
//   sweep_status.json  counts, and each failure with the tail of its log.
// Every file is replaced atomically.
#include "crackle/io/csv.hpp"
#include "crackle/io/file.hpp"
#include "crackle/sweep/case.hpp"
#include "crackle/sweep/report.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace crackle::sweep {

namespace detail {
inline bool contains(const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
}

inline const std::string* find_value(const CaseResult& r, const std::string& key) {
    for (const auto& [k, v] : r.summary)
        if (k == key) return &v;
    return nullptr;
}

inline std::string csv_line(const std::vector<std::string>& fields) {
    std::string line;
    for (std::size_t i = 0; i < fields.size(); ++i) {
        if (i) line += ',';
        line += io::detail::csv_field(fields[i]);
    }
    return line + '\n';
}

// Union of keys over the cases, first met first; `keep` says which keys qualify.
template <class Keep>
std::vector<std::string> key_union(const std::vector<CaseResult>& cases, Keep keep) {
    std::vector<std::string> keys;
    for (const auto& r : cases)
        for (const auto& kv : r.summary)
            if (keep(kv.first) && !contains(keys, kv.first)) keys.push_back(kv.first);
    return keys;
}

inline std::string values_csv(const std::vector<CaseResult>& cases, const std::vector<std::string>& keys,
                              const std::vector<std::string>& leading_header,
                              std::vector<std::string> (*leading)(const CaseResult&)) {
    std::vector<std::string> header = leading_header;
    header.insert(header.end(), keys.begin(), keys.end());
    std::string text = csv_line(header);
    for (const auto& r : cases) {
        std::vector<std::string> row = leading(r);
        for (const auto& k : keys) {
            const std::string* v = find_value(r, k);
            row.push_back(v ? *v : std::string());
        }
        text += csv_line(row);
    }
    return text;
}
}  // namespace detail

// The text of table.csv: with `columns` empty, the union of keys minus "complete" and the
// volatile keys; a failed case keeps its row with empty values.
inline std::string table_csv(const std::vector<CaseResult>& cases, const Options& opt) {
    const auto keys = !opt.columns.empty()
                          ? opt.columns
                          : detail::key_union(cases, [&](const std::string& k) {
                                return k != "complete" && !detail::contains(opt.volatile_keys, k);
                            });
    return detail::values_csv(cases, keys, {"case"}, [](const CaseResult& r) {
        return std::vector<std::string>{r.id};
    });
}

inline std::string timings_csv(const std::vector<CaseResult>& cases, const Options& opt) {
    const auto keys = detail::key_union(cases, [&](const std::string& k) { return detail::contains(opt.volatile_keys, k); });
    return detail::values_csv(cases, keys, {"case", "state", "runner_wall_s", "rank"}, [](const CaseResult& r) {
        return std::vector<std::string>{r.id, to_string(r.state),
                                        r.state == CaseState::skipped ? std::string() : fmt::format("{:.3f}", r.wall_s),
                                        std::to_string(r.rank)};
    });
}

inline std::string failures_csv(const std::vector<CaseResult>& cases, const std::filesystem::path& folder) {
    std::string text = detail::csv_line({"case", "exit_code", "signal", "error", "log"});
    for (const auto& r : cases)
        if (r.state == CaseState::failed)
            text += detail::csv_line({r.id, std::to_string(r.exit_code), std::to_string(r.signal), r.error,
                                      (folder / r.id / "log.txt").string()});
    return text;
}

inline std::string status_json(const Report& rep) {
    nlohmann::ordered_json j;
    j["cases"] = rep.cases.size();
    j["ran"] = rep.ran;
    j["skipped"] = rep.skipped;
    j["failed"] = rep.failed;
    j["complete"] = rep.ok();
    if (!rep.interrupted.empty()) j["interrupted"] = rep.interrupted;
    j["ranks"] = rep.ranks;
    j["workers_per_rank"] = rep.workers;
    j["wall_s"] = rep.wall_s;
    nlohmann::ordered_json failures = nlohmann::ordered_json::array();
    for (const auto& r : rep.cases)
        if (r.state == CaseState::failed)
            failures.push_back({{"case", r.id}, {"exit_code", r.exit_code}, {"signal", r.signal},
                                {"error", r.error}, {"log_tail", r.log_tail}});
    j["failures"] = std::move(failures);
    // Replace, not throw, on bytes that are not UTF-8 (a crashing case's log may hold any).
    return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

inline void write_outputs(const Report& rep, const Options& opt, const std::filesystem::path& folder) {
    io::write_file_atomically(folder / "table.csv", table_csv(rep.cases, opt));
    io::write_file_atomically(folder / "timings.csv", timings_csv(rep.cases, opt));
    io::write_file_atomically(folder / "failures.csv", failures_csv(rep.cases, folder));
    io::write_file_atomically(folder / "sweep_status.json", status_json(rep));
}

}  // namespace crackle::sweep
