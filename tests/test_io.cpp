// Output writers: CSV, JSON summary, run folders, VTK frames, SVG pictures and plots, PNG, progress lines.
#include <doctest/doctest.h>

#include <unistd.h>
#include "test_out.hpp"

#include "crackle/io/csv.hpp"
#include "crackle/io/json.hpp"
#include "crackle/io/plot.hpp"
#include "crackle/io/png.hpp"
#include "crackle/io/progress.hpp"
#include "crackle/io/run_folder.hpp"
#include "crackle/io/snapshot.hpp"
#include "crackle/io/svg.hpp"
#include "crackle/io/vtk.hpp"

#include "../examples/support/png.hpp"

#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace crackle;
using namespace crackle::io;

namespace {

fs::path out_dir() { return test::test_dir("io"); }

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> parts;
    std::string cur;
    for (char c : s) {
        if (c == sep) parts.push_back(cur), cur.clear();
        else cur += c;
    }
    if (!cur.empty()) parts.push_back(cur);
    return parts;
}

std::size_t count(const std::string& s, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
    return n;
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Minimal XML well-formedness: tags nest and match, attribute values are quoted, entities known.
std::string xml_problem(const std::string& s) {
    std::vector<std::string> stack;
    std::size_t i = 0, roots = 0;
    const std::size_t n = s.size();
    while (i < n) {
        if (s[i] == '&') {
            const std::size_t semi = s.find(';', i);
            if (semi == std::string::npos || semi - i > 8) return "bad entity at " + std::to_string(i);
            const std::string e = s.substr(i + 1, semi - i - 1);
            if (e != "amp" && e != "lt" && e != "gt" && e != "quot" && e != "apos" && e[0] != '#')
                return "unknown entity " + e;
            i = semi + 1;
            continue;
        }
        if (s[i] != '<') { ++i; continue; }
        if (s.compare(i, 4, "<!--") == 0) {
            const std::size_t e = s.find("-->", i);
            if (e == std::string::npos) return "unterminated comment";
            i = e + 3;
            continue;
        }
        if (s.compare(i, 2, "<?") == 0) {
            const std::size_t e = s.find("?>", i);
            if (e == std::string::npos) return "unterminated declaration";
            i = e + 2;
            continue;
        }
        std::size_t j = i + 1;
        const bool closing = j < n && s[j] == '/';
        if (closing) ++j;
        const std::size_t name_start = j;
        while (j < n && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == ':' || s[j] == '-' || s[j] == '_')) ++j;
        const std::string name = s.substr(name_start, j - name_start);
        if (name.empty()) return "tag without a name at " + std::to_string(i);
        char quote = 0;
        for (; j < n; ++j) {
            const char c = s[j];
            if (quote) {
                if (c == quote) quote = 0;
                else if (c == '<') return "'<' inside an attribute of " + name;
            } else if (c == '"' || c == '\'') {
                quote = c;
            } else if (c == '>') {
                break;
            } else if (c == '=' && j + 1 < n && s[j + 1] != '"' && s[j + 1] != '\'') {
                return "unquoted attribute in " + name;
            }
        }
        if (j >= n) return "unterminated tag " + name;
        const bool self_closing = s[j - 1] == '/';
        if (closing) {
            if (stack.empty() || stack.back() != name) return "mismatched </" + name + ">";
            stack.pop_back();
        } else if (!self_closing) {
            if (stack.empty()) ++roots;
            stack.push_back(name);
        } else if (stack.empty()) {
            ++roots;
        }
        i = j + 1;
    }
    if (!stack.empty()) return "unclosed <" + stack.back() + ">";
    if (roots != 1) return "expected one root element, found " + std::to_string(roots);
    return "";
}

std::string attribute(const std::string& tag, const std::string& name) {
    const std::size_t p = tag.find(" " + name + "=\"");
    if (p == std::string::npos) return "";
    const std::size_t start = p + name.size() + 3;
    return tag.substr(start, tag.find('"', start) - start);
}

// The part of an SVG from <g id="id"...> up to the next top-level section.
std::string section(const std::string& svg, const std::string& id) {
    const std::size_t start = svg.find("<g id=\"" + id + "\"");
    if (start == std::string::npos) return "";
    std::size_t end = svg.find("<g id=\"", start + 1);
    if (end == std::string::npos) end = svg.size();
    return svg.substr(start, end - start);
}

ParticleSnapshot<2> small_snapshot() {
    ParticleSnapshot<2> s;
    for (int i = 0; i < 5; ++i) {
        s.position.push_back(Vec<2>(i * 2e-6, 0.1 * i * 1e-6));
        s.velocity.push_back(Vec<2>(0.1 * i, -0.2 * i));
        s.force.push_back(Vec<2>(1e-3 * i, 2e-3));
        s.radius.push_back(1e-6 * (1.0 + 0.1 * i));
        s.phase.push_back(static_cast<std::uint16_t>(i % 3));
        s.broken_pairs.push_back(i);
        s.spin.push_back(0.5 * i);
    }
    s.time = 1.25e-7;
    s.step = 1234;
    return s;
}

}  // namespace

TEST_CASE("csv: header once, rows round-trip bitwise, flushed as written") {
    const fs::path path = out_dir() / "io_series.csv";
    const std::vector<double> tricky = {0.1, 1.0 / 3.0, -0.0, std::numbers::pi, 1e-300,
                                        std::numeric_limits<double>::max(), 6.02214076e23};
    {
        CsvWriter csv(path, {"a", "b", "c", "d", "e", "f", "g"});
        csv.row(std::span<const double>(tricky));
        csv.row(1L, 2, 3.5, 4.25f, -7, 123456789012LL, 0.0);
        CHECK(csv.rows_written() == 2);
        // Flushed: the rows are on disk while the writer is still open.
        const auto lines = split(read_text_file(path), '\n');
        REQUIRE(lines.size() == 3);
        CHECK(lines[0] == "a,b,c,d,e,f,g");
        const auto cells = split(lines[1], ',');
        REQUIRE(cells.size() == tricky.size());
        for (std::size_t i = 0; i < cells.size(); ++i) CHECK(same_bits(std::stod(cells[i]), tricky[i]));
        CHECK(lines[2] == "1,2,3.5,4.25,-7,123456789012,0");

        CHECK_THROWS_AS(csv.row(1.0, 2.0), InvalidArgument);
        const std::vector<double> wide(8, 1.0);
        CHECK_THROWS_AS(csv.row(std::span<const double>(wide)), InvalidArgument);
        CHECK(csv.rows_written() == 2);
    }
    CHECK_THROWS_AS((CsvWriter(path, {})), InvalidArgument);
    CHECK_THROWS_AS((CsvWriter(path, {"x", "x"})), InvalidArgument);
    const fs::path bad = out_dir() / "no_such_dir" / "x.csv";
    try {
        CsvWriter w(bad, {"x"});
        FAIL("opening a file in a missing directory should throw");
    } catch (const std::runtime_error& e) {
        CHECK(std::string(e.what()).find(bad.string()) != std::string::npos);
    }
}

TEST_CASE("json: flat summary round-trips through read_flat_json, atomically") {
    const fs::path path = out_dir() / "io_summary.json";
    JsonSummary s;
    s.set("E_Pa", 3.1e9).set("name", "x \"quoted\"\n\tline").set("periodic", 0).set("nu", 0.35);
    s.set("tiny", 4.9406564584124654e-320 * 1e10).set("third", 1.0 / 3.0).set("steps", 123456789012345L);
    s.set("ok", true).set("bad", std::nan("")).set("inf", -std::numeric_limits<double>::infinity());
    s.set("unit", std::string("\u00b5m")).set("nu", 0.3);  // replaced in place
    CHECK(s.size() == 11);
    CHECK(s.nonfinite_keys() == std::vector<std::string>{"bad", "inf"});
    s.write(path);
    CHECK(fs::exists(path));
    CHECK_FALSE(fs::exists(path.string() + ".partial"));

    const std::string text = read_text_file(path);
    CHECK(text.find("\"bad\": null") != std::string::npos);
    CHECK(text.find("\"name\": \"x \\\"quoted\\\"\\n\\tline\"") != std::string::npos);
    CHECK(text.find("\"E_Pa\"") < text.find("\"name\""));  // insertion order
    CHECK(text.find("\"nu\": 0.3,") < text.find("\"tiny\""));

    const auto m = read_flat_json(path);
    CHECK(m.size() == 9);  // the two strings are skipped
    CHECK(same_bits(m.at("E_Pa"), 3.1e9));
    CHECK(same_bits(m.at("nu"), 0.3));
    CHECK(same_bits(m.at("tiny"), 4.9406564584124654e-320 * 1e10));
    CHECK(same_bits(m.at("third"), 1.0 / 3.0));
    CHECK(m.at("steps") == 123456789012345.0);
    CHECK(m.at("periodic") == 0.0);
    CHECK(m.at("ok") == 1.0);
    CHECK(std::isnan(m.at("bad")));
    CHECK(std::isnan(m.at("inf")));
    CHECK_FALSE(m.contains("name"));

    CHECK_THROWS_AS(parse_flat_json("{\"a\": {\"b\": 1}}"), std::runtime_error);
    CHECK_THROWS_AS(parse_flat_json("{\"a\": 1"), std::runtime_error);
    CHECK(parse_flat_json(" { } ").empty());
    CHECK(parse_flat_json("{\"k\\u0041\": -2.5e-3}").at("kA") == -2.5e-3);
    CHECK(parse_flat_json_strings(text).at("unit") == "\u00b5m");
    // A repeated key would silently take the last value: refused, naming it.
    try {
        parse_flat_json("{\"a\": 1, \"b\": 2, \"a\": 3}", "dup.json");
        FAIL("a duplicate key was accepted");
    } catch (const std::runtime_error& e) {
        CHECK(std::string(e.what()).find("duplicate key \"a\"") != std::string::npos);
        CHECK(std::string(e.what()).find("dup.json") != std::string::npos);
    }
}

namespace {
fs::path fresh_dir(const char* name) {
    const fs::path d = out_dir() / name;
    fs::remove_all(d);
    fs::remove_all(d.string() + ".previous");
    return d;
}
std::string refusal(const fs::path& dir) {
    try {
        require_complete_run(dir);
    } catch (const RunFolderError& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST_CASE("run folder: marker first, complete only at the end, readers refuse anything else") {
    const fs::path dir = fresh_dir("io_run_folder");
    CHECK(refusal(dir).find("no such folder") != std::string::npos);
    {
        RunFolder run(dir, "test_io");
        CHECK(fs::exists(dir / "RUNNING"));
        CHECK(read_text_file(dir / "RUNNING").find("program test_io") != std::string::npos);
        CHECK(run.previous().empty());
        // While it runs (or after a kill, which leaves the same state), readers refuse it.
        const std::string why = refusal(dir);
        CHECK(why.find("RUNNING marker is still there") != std::string::npos);
        CHECK(why.find(dir.string()) != std::string::npos);
        CsvWriter csv(run.file("series.csv"), {"step"});
        csv.row(1);
        JsonSummary s;
        s.set("steps", 1);
        run.finish(s);
    }
    CHECK_FALSE(fs::exists(dir / "RUNNING"));
    const auto m = require_complete_run(dir);
    CHECK(m.at("complete") == 1.0);
    CHECK(m.at("steps") == 1.0);

    // A rerun moves the finished run aside before writing: never an old summary beside a new CSV.
    {
        RunFolder again(dir, "test_io");
        CHECK(again.previous() == fs::path(dir.string() + ".previous"));
        CHECK(fs::exists(again.previous() / "summary.json"));
        CHECK(fs::exists(again.previous() / "series.csv"));
        CHECK_FALSE(fs::exists(dir / "summary.json"));
        CHECK_FALSE(fs::exists(dir / "series.csv"));
        again.fail("target strain not reached", JsonSummary{});
    }
    const std::string failed = refusal(dir);
    CHECK(failed.find("\"complete\": false (target strain not reached)") != std::string::npos);

    // An exception on its way out: the summary says incomplete, the marker goes.
    try {
        RunFolder third(dir, "test_io");
        throw std::runtime_error("boom");
    } catch (const std::runtime_error&) {
    }
    CHECK_FALSE(fs::exists(dir / "RUNNING"));
    CHECK(refusal(dir).find("stopped with an error") != std::string::npos);

    // Summaries a RunFolder did not write: no "complete" key, or none at all.
    const fs::path bare = fresh_dir("io_run_folder_bare");
    fs::create_directories(bare);
    CHECK(refusal(bare).find("no summary.json") != std::string::npos);
    JsonSummary old;
    old.set("E_Pa", 1.0);
    old.write(bare / "summary.json");
    CHECK(refusal(bare).find("no \"complete\" key") != std::string::npos);
}

TEST_CASE("run folder: a folder no run wrote is refused, never moved") {
    const fs::path dir = fresh_dir("io_run_folder_user");
    fs::create_directories(dir);
    write_file_atomically(dir / "notes.txt", "mine\n");
    try {
        RunFolder run(dir, "test_io");
        FAIL("a user's folder was taken as a run folder");
    } catch (const RunFolderError& e) {
        CHECK(std::string(e.what()).find("not empty and not an earlier run's folder") != std::string::npos);
    }
    CHECK(fs::exists(dir / "notes.txt"));
    CHECK_FALSE(fs::exists(dir.string() + ".previous"));
    CHECK_THROWS_AS(RunFolder(fs::path{}), RunFolderError);
    // An empty folder is fine to use.
    const fs::path empty = fresh_dir("io_run_folder_empty");
    fs::create_directories(empty);
    RunFolder run(empty, "test_io");
    CHECK(fs::exists(empty / "RUNNING"));
    run.finish({});
}

namespace {
std::string run_folder_refusal(auto&& open) {
    try {
        open();
    } catch (const RunFolderError& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST_CASE("run folder: one run at a time; a second run or a resume of a live folder is refused naming its pid") {
    const fs::path dir = fresh_dir("io_run_folder_live");
    const std::string pid = fmt::format("pid {}", getpid());
    {
        RunFolder first(dir, "test_io");
        // flock is per open file: a second opening conflicts even within one process.
        const auto second = run_folder_refusal([&] { RunFolder again(dir, "test_io"); });
        CHECK(second.find("in use by another run") != std::string::npos);
        CHECK(second.find(pid) != std::string::npos);
        CHECK(run_folder_refusal([&] { RunFolder again(dir, "test_io", RunFolder::Continue{}); }).find(pid) !=
              std::string::npos);
        CHECK_FALSE(fs::exists(dir.string() + ".previous"));  // the live folder was not moved aside
        CHECK(refusal(dir).find("the run is going on") != std::string::npos);
        first.finish({});
    }
    // A killed run's marker (no process holds its lock) blocks nothing, and says it was killed.
    const fs::path killed = fresh_dir("io_run_folder_killed");
    fs::create_directories(killed);
    write_file_atomically(killed / "RUNNING", "pid 4242\nstarted 2024-01-01T00:00:00Z\nprogram x\n");
    CHECK(refusal(killed).find("the run was killed") != std::string::npos);
    {
        RunFolder rerun(killed, "test_io");
        CHECK(read_text_file(rerun.previous() / "RUNNING").find("pid 4242") != std::string::npos);  // kept: it was killed
        rerun.finish({});
    }
    const fs::path resumable = fresh_dir("io_run_folder_resumable");
    fs::create_directories(resumable);
    write_file_atomically(resumable / "RUNNING", "pid 4242\nstarted 2024-01-01T00:00:00Z\nprogram x\n");
    {
        RunFolder resumed(resumable, "test_io", RunFolder::Continue{});
        CHECK(read_text_file(resumable / "RUNNING").find(pid) != std::string::npos);
        resumed.finish({});
    }
    // A finished folder that cannot be moved aside is left as it was: no marker in it.
    const fs::path blocked = fresh_dir("io_run_folder_blocked");
    { RunFolder(blocked, "test_io").finish({}); }
    fs::create_directories(blocked.string() + ".previous");
    write_file_atomically(blocked.string() + ".previous/notes.txt", "mine\n");
    CHECK(run_folder_refusal([&] { RunFolder again(blocked, "test_io"); }).find("in the way") != std::string::npos);
    CHECK_FALSE(fs::exists(blocked / "RUNNING"));
    CHECK(require_complete_run(blocked).at("complete") == 1.0);
}

TEST_CASE("run folder: a summary with a NaN its key did not declare is not complete; csv refuses NaN likewise") {
    const fs::path dir = fresh_dir("io_run_folder_nan");
    {
        RunFolder run(dir, "test_io");
        JsonSummary s;
        s.set("E_Pa", NAN).set("crack_angle_deg", NAN).may_be_empty("crack_angle_deg");
        CHECK(run_folder_refusal([&] { run.finish(s); }).find("no finite value for E_Pa") != std::string::npos);
    }
    CHECK(refusal(dir).find("\"complete\": false") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "RUNNING"));
    {
        RunFolder run(dir, "test_io");
        JsonSummary s;
        s.set("crack_angle_deg", NAN).may_be_empty("crack_angle_deg");
        run.finish(s);
    }
    CHECK(require_complete_run(dir).at("complete") == 1.0);

    CsvWriter csv(dir / "t.csv", {"strain", "angle"}, {"angle"});
    csv.row(0.5, NAN);  // a column that may be empty: an empty field
    try {
        csv.row(NAN, 1.0);
        FAIL("NaN written to a column that may not be empty");
    } catch (const crackle::InvalidArgument& e) {
        CHECK(std::string(e.what()).find("column 'strain' of row 2 is nan") != std::string::npos);
    }
    const double inf[] = {1.0, INFINITY};
    csv.row(inf);
    CHECK(read_text_file(dir / "t.csv") == "strain,angle\n0.5,\n1,\n");
    CHECK_THROWS_AS(CsvWriter(dir / "u.csv", {"a"}, {"b"}), crackle::InvalidArgument);
}

TEST_CASE("run folder: an output folder that is, contains or lies inside an input is refused, naming the option") {
    const fs::path root = fresh_dir("io_run_folder_inputs");
    fs::create_directories(root / "params");
    write_file_atomically(root / "params" / "matrix.json", "{}\n");
    const auto why = [&](const fs::path& out, RunInputs in) {
        return run_folder_refusal([&] { RunFolder run(out, "test_io", in); });
    };
    CHECK(why(root / "params", {{"--parameters", root / "params"}}).find("is the folder of --parameters") !=
          std::string::npos);
    CHECK(why(root / "params/", {{"--parameters", root / "." / "params"}}).find("--parameters") != std::string::npos);
    CHECK(why(root, {{"--parameters", root / "params"}}).find("contains the folder of --parameters") != std::string::npos);
    CHECK(why(root / "params" / "run", {{"--packing", root / "params" / "matrix.json"}}).find("is inside the folder of "
                                                                                             "--packing") !=
          std::string::npos);
    CHECK(fs::exists(root / "params" / "matrix.json"));
    CHECK_FALSE(fs::exists(root / "params" / "run"));
    CHECK(why(root / "elsewhere", {{"--parameters", root / "params"}, {"--packing", ""}}).empty());
}

TEST_CASE("vtk: vtp frame has the counts, arrays and finite values; pvd stays valid") {
    const ParticleSnapshot<2> s = small_snapshot();
    const std::string vtp = vtp_string(s);
    CHECK(xml_problem(vtp) == "");
    CHECK(vtp.find("NumberOfPoints=\"5\"") != std::string::npos);
    CHECK(vtp.find("NumberOfVerts=\"5\"") != std::string::npos);

    std::map<std::string, std::pair<int, std::size_t>> arrays;  // name -> components, values
    for (std::size_t p = vtp.find("<DataArray"); p != std::string::npos; p = vtp.find("<DataArray", p + 1)) {
        const std::size_t close = vtp.find('>', p), end = vtp.find("</DataArray>", close);
        const std::string tag = vtp.substr(p, close - p);
        const std::string comps = attribute(tag, "NumberOfComponents");
        std::istringstream values(vtp.substr(close + 1, end - close - 1));
        std::size_t count_values = 0;
        for (std::string tok; values >> tok; ++count_values) {
            const double v = std::stod(tok);
            CHECK(std::isfinite(v));
        }
        arrays[attribute(tag, "Name")] = {comps.empty() ? 1 : std::stoi(comps), count_values};
    }
    const std::map<std::string, int> expected = {{"radius", 1}, {"velocity", 3},     {"force", 3},
                                                 {"phase", 1},  {"broken_pairs", 1}, {"spin", 1},
                                                 {"position", 3}, {"connectivity", 1}, {"offsets", 1}};
    for (const auto& entry : expected) {  // not a structured binding: clang 14 cannot capture those
        const std::string& name = entry.first;
        const int comps = entry.second;
        REQUIRE_MESSAGE(arrays.contains(name), name);
        CHECK(arrays[name].first == comps);
        CHECK(arrays[name].second == 5u * static_cast<std::size_t>(comps));
    }
    CHECK(vtp.find("type=\"Int32\" Name=\"phase\"") != std::string::npos);
    CHECK_FALSE(arrays.contains("finite"));

    ParticleSnapshot<2> broken = s;
    broken.velocity[3].x() = std::nan("");
    const std::string vtp_bad = vtp_string(broken);
    CHECK(vtp_bad.find("Name=\"finite\"") != std::string::npos);
    CHECK(vtp_bad.find("nan") == std::string::npos);

    ParticleSnapshot<2> inconsistent = s;
    inconsistent.radius.pop_back();
    CHECK_THROWS_AS(vtp_string(inconsistent), InvalidArgument);

    ParticleSnapshot<3> s3;
    s3.position = {Vec<3>(0, 0, 1e-6), Vec<3>(1e-6, 0, 0)};
    s3.spin = {Vec<3>(0, 0, 1), Vec<3>(1, 0, 0)};
    const std::string vtp3 = vtp_string(s3);
    CHECK(xml_problem(vtp3) == "");
    CHECK(vtp3.find("Name=\"spin\" NumberOfComponents=\"3\"") != std::string::npos);

    const fs::path dir = out_dir() / "io_frames";
    fs::create_directories(dir);
    PvdCollection pvd(dir / "particles.pvd");
    CHECK(xml_problem(read_text_file(pvd.path())) == "");
    for (int k = 0; k < 3; ++k) {
        ParticleSnapshot<2> f = s;
        f.time = 1e-6 * k;
        const fs::path frame = pvd.write_frame(f);
        CHECK(fs::exists(frame));
        const std::string index = read_text_file(pvd.path());
        CHECK(xml_problem(index) == "");
        CHECK(count(index, "<DataSet ") == static_cast<std::size_t>(k + 1));
        CHECK(index.find("file=\"" + frame.filename().string() + "\"") != std::string::npos);
    }
    CHECK_FALSE(fs::exists(dir / "particles.pvd.partial"));
}

TEST_CASE("svg: one circle per particle, mark and fibre; legend counts; well-formed") {
    ParticleSnapshot<2> s = small_snapshot();
    s.position.push_back(Vec<2>(std::nan(""), 0.0));  // not drawable: skipped
    s.radius.push_back(1e-6);
    s.phase.push_back(0);
    s.velocity.clear(), s.force.clear(), s.broken_pairs.clear(), s.spin.clear();
    const std::vector<DamageMark> marks = {{Vec<2>(1e-6, 0.0), DamageMark::matrix_crack},
                                           {Vec<2>(2e-6, 0.0), DamageMark::debonding},
                                           {Vec<2>(3e-6, 0.0), DamageMark::debonding},
                                           {Vec<2>(4e-6, 0.0), DamageMark::fibre_break},
                                           {Vec<2>(5e-6, 0.0), 17}};  // unknown kind: drawn as other
    const std::vector<FibreOutline> fibres = {{Vec<2>(4e-6, 0.0), 3e-6}};
    SvgOptions o;
    o.title = "test <&> picture";
    const std::string svg = svg_string(s, marks, fibres, o);
    CHECK(xml_problem(svg) == "");
    CHECK(svg.find("viewBox=") != std::string::npos);
    CHECK(count(section(svg, "particles"), "<circle") == 5);
    CHECK(count(section(svg, "damage"), "<circle") == 5);
    CHECK(count(section(svg, "fibres"), "<circle") == 1);
    CHECK(count(section(svg, "damage"), "<g class=\"m1\">") == 1);
    CHECK(svg.find("fibre/matrix debonding: 2") != std::string::npos);
    CHECK(svg.find("other: 1") != std::string::npos);
    CHECK(svg.find("matrix (2)") != std::string::npos);  // phases 0,1,2,0,1; the NaN one is skipped
    CHECK(svg.find("fibre (2)") != std::string::npos);
    CHECK(svg.find("test &lt;&amp;&gt; picture") != std::string::npos);
    CHECK(svg.find("style=") == std::string::npos);  // no per-element styles

    SvgOptions bare;
    bare.legend = bare.scale_bar = bare.damage = false;
    const std::string plain = svg_string(s, marks, {}, bare);
    CHECK(xml_problem(plain) == "");
    CHECK(section(plain, "damage").empty());
    CHECK(section(plain, "legend").empty());
    CHECK(xml_problem(svg_string(ParticleSnapshot<2>{})) == "");  // empty picture still valid
}

TEST_CASE("plot: series, axes, legend; non-finite points skipped") {
    std::vector<double> x, y1, y2;
    for (int i = 0; i <= 50; ++i) {
        x.push_back(i * 1e-3);
        y1.push_back(3.0 * i);
        y2.push_back(i == 20 ? std::nan("") : 2.0 * i);
    }
    LinePlot p;
    p.title("stress & strain").xlabel("strain").ylabel("stress (MPa)");
    p.add_series("loading", x, y1);
    p.add_series("model <b>", x, y2, {.colour = "#d55e00", .markers = true, .dash = "5 3"});
    const std::string svg = p.svg();
    CHECK(xml_problem(svg) == "");
    CHECK(count(svg, "<g class=\"series\"") == 2);
    CHECK(count(svg, "<path class=\"s\"") == 2);
    CHECK(count(section(svg, "series"), "<circle") == 50);  // 51 points, one NaN
    CHECK(svg.find("model &lt;b&gt;") != std::string::npos);
    CHECK(svg.find("nan") == std::string::npos);
    CHECK(svg.find(">100<") != std::string::npos);  // a round tick label
    const std::vector<double> shorter(3, 0.0);
    CHECK_THROWS_AS(p.add_series("bad", x, shorter), InvalidArgument);
    CHECK(xml_problem(LinePlot{}.svg()) == "");
}

TEST_CASE("png: no converter installed, no PNG (the library runs no programs)") {
    const fs::path svg = out_dir() / "io_png_none.svg", png = out_dir() / "io_png_none.png";
    write_svg(svg, small_snapshot());
    write_file_atomically(png, "stale");  // never reported as this picture's PNG
    set_png_converter({});
    CHECK_FALSE(svg_to_png(svg, png, 300));
    CHECK_FALSE(fs::exists(png));
    CHECK_THROWS_AS(svg_to_png(out_dir() / "missing.svg", png), std::runtime_error);
    CHECK_THROWS_AS(svg_to_png(svg, png, -1), InvalidArgument);
}

TEST_CASE("png: rsvg-convert through the examples' converter" *
          doctest::skip(!examples::find_on_path("rsvg-convert").has_value())) {
    const fs::path svg = out_dir() / "io_png_source.svg", png = out_dir() / "io_png_source.png";
    write_svg(svg, small_snapshot());
    REQUIRE(examples::install_rsvg_converter());
    const bool converted = svg_to_png(svg, png, 300);
    set_png_converter({});
    REQUIRE(converted);
    const std::string bytes = read_text_file(png);
    REQUIRE(bytes.size() > 8);
    CHECK(bytes.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST_CASE("progress: throttled by wall time, whole lines off a terminal") {
    double t = 0.0;
    std::ostringstream log;
    ProgressOptions opt;
    opt.clock = [&t] { return t; };
    opt.tty = false;
    {
        Progress p("compression", 1000000, log, opt);
        for (long step = 0; step <= 1000000; step += 1000) {
            t = static_cast<double>(step) / 2.3e5;  // 2.3e5 steps per simulated second
            p.update(step, "stress=1.0 MPa");
        }
        CHECK(p.reports() >= 2);
        CHECK(p.reports() <= 3);  // 4.35 s in all: about every 2 s plus the final one
        p.finish();               // already finished: nothing more
    }
    const std::string text = log.str();
    CHECK(text.find('\r') == std::string::npos);
    CHECK(text.find("100.0 %  step 1000000/1000000") != std::string::npos);
    CHECK(text.back() == '\n');

    t = 0.0;
    Progress fmt_only("compression", 1000000, log, opt);
    const std::string line = fmt_only.line(450000, "stress=41.2 MPa", 450000 / 2.3e6);
    CHECK(line == "[compression]   45.0 %  step 450000/1000000  2.3 Ms/s  ETA 0 s  stress=41.2 MPa");
    CHECK(Progress::format_duration(200) == "3 min 20 s");
    CHECK(Progress::format_duration(7500) == "2 h 05 min");

    std::ostringstream tty_log, quiet_log;
    opt.tty = true;
    {
        Progress p("run", 10, tty_log, opt);
        t = 5.0;
        p.update(5);
        t = 6.0;
        p.update(7);  // within the interval: no report
    }  // destructor ends the open line
    CHECK(tty_log.str() == "\r[run]   50.0 %  step 5/10  1 s/s  ETA 5 s\x1b[K\n");
    opt.quiet = true;
    {
        Progress p("run", 10, quiet_log, opt);
        t = 100.0;
        p.update(10);
        p.finish();
    }
    CHECK(quiet_log.str().empty());
}

TEST_CASE("demo pictures: a busy scene keeps every mark, its legend counts them (look: crackle_io_demo.svg)") {
    // A few hundred particles on a jittered hexagonal grid with two fibres, damage near them.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(-0.25, 0.25), unit(0.0, 1.0);
    const double a = 5e-6, width = 150e-6, height = 100e-6;
    const std::vector<FibreOutline> fibres = {{Vec<2>(45e-6, 50e-6), 24e-6}, {Vec<2>(112e-6, 48e-6), 22e-6}};
    ParticleSnapshot<2> s;
    std::vector<DamageMark> marks;
    for (int j = 0; j * a * 0.866 < height; ++j)
        for (int i = 0; (i + 0.5 * (j % 2)) * a < width; ++i) {
            const Vec<2> p((i + 0.5 * (j % 2) + jitter(rng) * 0.2) * a, (j * 0.866 + jitter(rng) * 0.2) * a);
            std::uint16_t phase = 0;
            double gap = 1e9;
            for (const auto& f : fibres) gap = std::min(gap, (p - f.centre).norm() - f.radius);
            if (gap < -2.5e-6) phase = 1;
            else if (gap < 1e-6) phase = 2;
            s.position.push_back(p);
            s.radius.push_back(a * (0.44 + 0.04 * jitter(rng)));
            s.phase.push_back(phase);
            const double roll = unit(rng);
            const Vec<2> at = p + Vec<2>(0.5 * a, 0.0);
            if (phase == 2 && roll < 0.35) marks.push_back({at, DamageMark::debonding});
            else if (phase == 0 && p.y() > 20e-6 && p.y() < 30e-6 && roll < 0.4) marks.push_back({at, DamageMark::matrix_crack});
            else if (phase == 1 && roll < 0.03) marks.push_back({at, DamageMark::fibre_break});
        }
    SvgOptions o;
    o.title = "Transverse compression, step 450000";
    const fs::path svg = out_dir() / "crackle_io_demo.svg";
    write_svg(svg, s, marks, fibres, o);
    const std::string text = read_text_file(svg);
    CHECK(xml_problem(text) == "");
    CHECK(s.size() > 300);
    int per_kind[DamageMark::kind_count] = {};
    for (const auto& m : marks) ++per_kind[m.kind];
    for (int k = 0; k < 3; ++k) {
        CAPTURE(k);
        REQUIRE(per_kind[k] > 0);  // the scene has every kind, so the legend must list each with its count
        CHECK(text.find(fmt::format("{}: {}", damage_kind_name(k), per_kind[k])) != std::string::npos);
    }

    std::vector<double> eps, sig, sig2, env_x, env_y;
    for (int i = 0; i <= 400; ++i) {
        const double e = i * 5e-5;
        eps.push_back(e * 100.0);  // %
        sig.push_back(e < 0.012 ? 3.1e3 * e * (1 - 20 * e) : std::max(0.0, 28.3 - 1.5e3 * (e - 0.012)));
        sig2.push_back(i % 97 == 50 ? std::nan("") : 2.6e3 * e * (1 - 18 * e));
    }
    for (int k = 0; k < 12; ++k) env_x.push_back(0.1 * k * 1.5), env_y.push_back(10.0 + 1.2 * k);
    LinePlot p;
    p.title("Stress-strain, transverse compression").xlabel("strain (%)").ylabel("stress (MPa)");
    p.add_series("DEM, periodic", eps, sig).add_series("DEM, free edges", eps, sig2, {.dash = "6 3"});
    p.add_series("peaks", env_x, env_y, {.line_width = 0, .markers = true});
    const fs::path plot = out_dir() / "crackle_plot_demo.svg";
    p.write(plot);
    CHECK(xml_problem(read_text_file(plot)) == "");
}
