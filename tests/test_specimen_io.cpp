// The packing file (specimen/packing_io.hpp) and the fibre file reader: exact round trip,
// metadata, and errors that name the file and line.
#include "crackle/specimen/packing_io.hpp"
#include "crackle/specimen/rve.hpp"

#include <doctest/doctest.h>
#include "test_out.hpp"

#include <bit>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;
using namespace crackle;
using namespace crackle::specimen;

namespace {

fs::path out_dir() { return test::test_dir("specimen_io"); }

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// A small hand-made packing with awkward numbers (no short decimal form) and two phases.
Packing sample() {
    Packing p;
    p.width = 1e-5 / 3.0;
    p.height = 2e-5 / 7.0;
    p.seed = 42;
    for (int i = 0; i < 25; ++i) {
        p.position.emplace_back(p.width * (i + 0.5) / 25.0, p.height * std::sqrt((i + 0.3) / 26.0));
        p.radius.push_back(1e-8 * (2.0 + std::sin(i)));  // apart: the reader refuses overlaps
        p.phase.push_back(static_cast<std::uint16_t>(i % 3 == 0));
    }
    return p;
}

struct Failure {
    std::string message;
    std::size_t line = 0, column = 0;
};
// The error of parsing `text`.
Failure error_of(const std::string& text) {
    try {
        parse_packing_csv(text, "test.csv");
    } catch (const PackingFileError& e) {
        return {e.what(), e.line(), e.column()};
    }
    return {"(no PackingFileError)"};
}

const std::string head =
    "# crackle packing v1\n# width_m: 1e-05\n# height_m: 1e-05\n# particles: 2\nx_m,y_m,radius_m,phase\n";

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("packing file: write then read gives the same bits, phases and metadata") {
    const Packing p = sample();
    const fs::path path = out_dir() / "packing.csv";
    write_packing_csv(path, p, {{"note", "hand made"}, {"source_um", "3.333"}});
    PackingMetadata meta;
    const Packing q = read_packing_csv(path, &meta);
    REQUIRE(q.size() == p.size());
    CHECK(same_bits(q.width, p.width));
    CHECK(same_bits(q.height, p.height));
    CHECK(q.seed == 42);
    for (std::size_t i = 0; i < p.size(); ++i) {
        CHECK(same_bits(q.position[i].x(), p.position[i].x()));
        CHECK(same_bits(q.position[i].y(), p.position[i].y()));
        CHECK(same_bits(q.radius[i], p.radius[i]));
        CHECK(q.phase[i] == p.phase[i]);
    }
    auto value = [&](const std::string& k) {
        for (const auto& [key, v] : meta)
            if (key == k) return v;
        return std::string("(missing)");
    };
    CHECK(value("particles") == "25");
    CHECK(value("phase_0") == "16");
    CHECK(value("phase_1") == "9");
    CHECK(value("note") == "hand made");
    CHECK(std::stod(value("porosity")) == doctest::Approx(porosity(p)).epsilon(1e-14));
    // The text is what the format comment in packing_io.hpp promises.
    const std::string text = packing_csv_string(p);
    CHECK(text.rfind("# crackle packing v1\n", 0) == 0);
    CHECK(contains(text, "\nx_m,y_m,radius_m,phase\n"));
}

TEST_CASE("packing file: CRLF endings, blank lines and free comments are accepted") {
    std::string text = "# crackle packing v1\r\n# made by hand: two discs\r\n\r\n# width_m: 1e-05\r\n"
                       "# height_m: 2e-05\r\n# particles: 2\r\nx_m,y_m,radius_m,phase\r\n"
                       "1e-6,2e-6,3e-7,0\r\n\r\n# a comment between rows\r\n4e-6, 5e-6 ,2.5e-7,1\r\n";
    const Packing p = parse_packing_csv(text);
    REQUIRE(p.size() == 2);
    CHECK(p.height == 2e-5);
    CHECK(p.position[1].y() == 5e-6);
    CHECK(p.phase[1] == 1);
}

TEST_CASE("packing file: every malformed input names the line and what is wrong") {
    struct Case {
        std::string text, expect;
        std::size_t line, column = 0;
    };
    const Case cases[] = {
        {"x_m,y_m,radius_m,phase\n", "not a crackle packing file", 1},
        {"", "empty file", 0},
        {"# crackle packing v1\n# height_m: 1e-05\n# particles: 1\nx_m,y_m,radius_m,phase\n", "missing '# width_m", 4},
        {"# crackle packing v1\n# width_m: -1\n", "'width_m' must be > 0", 2},
        {"# crackle packing v1\n# width_m: abc\n", "'width_m' must be a finite number", 2},
        {"# crackle packing v1\n# width_m: 1\n# height_m: 1\n# particles: 2.5\n", "'particles' must be a count", 4},
        {"# crackle packing v1\n# width_m: 1\n# height_m: 1\n# particles: 1\nx,y,r,phase\n", "expected the column header", 5},
        {head + "1e-6,1e-6,2e-7\n", "expected 4 fields", 6},
        {head + "1e-6,1e-6,2e-7,0,7\n", "expected 4 fields", 6},
        {head + "1e-6,oops,2e-7,0\n", "y_m must be a finite number, got 'oops'", 6, 6},
        {head + "1e-6,1e-6,inf,0\n", "radius_m must be a finite number", 6, 11},
        {head + "1e-6,1e-6,0,0\n", "radius_m must be > 0", 6, 11},
        {head + "1e-6,1e-6,2e-7,1.5\n", "phase must be an integer", 6, 16},
        {head + "1e-6,1e-6,2e-7,70000\n", "phase must be an integer", 6, 16},
        {head + "2e-5,1e-6,2e-7,0\n", "outside the box", 6, 1},
        {head + "1e-6,2e-6,nan,0\n", "radius_m must be a finite number", 6, 11},
        // A duplicated row, and a particle almost inside another: both rows named.
        {head + "1e-6,1e-6,2e-7,0\n1e-6,1e-6,2e-7,0\n", "coincides with the particle of line 6", 7, 1},
        {head + "1e-6,1e-6,2e-7,0\n1.004e-6,1e-6,2e-7,0\n", "overlaps the particle of line 6 by 1.98 x the smaller radius (max_overlap 0.5)", 7, 1},
        {head + "1e-6,1e-6,2e-7,0\n", "1 particle rows but 'particles: 2'", 6},
        {head + "1e-6,1e-6,2e-7,0\n2e-6,1e-6,2e-7,0\n3e-6,1e-6,2e-7,0\n", "more rows than 'particles: 2'", 8},
        {"# crackle packing v1\n# width_m: 1\n", "no column header", 2},
    };
    for (const auto& c : cases) {
        CAPTURE(c.text);
        const auto [msg, line, column] = error_of(c.text);
        CAPTURE(msg);
        CHECK(contains(msg, c.expect));
        CHECK(line == c.line);
        CHECK(column == c.column);
        const auto where = c.column ? fmt::format("test.csv:{}:{}: ", c.line, c.column) : fmt::format("test.csv:{}: ", c.line);
        CHECK(msg.rfind(where, 0) == 0);
    }
    // A missing file names its path.
    try {
        read_packing_csv(out_dir() / "does_not_exist.csv");
        FAIL("no exception");
    } catch (const std::runtime_error& e) {
        CHECK(contains(e.what(), "does_not_exist.csv"));
    }
}

TEST_CASE("fibre file: write_fibres_csv then read_fibres_csv round trip, errors with lines") {
    FibreLayout l;
    l.box = 3e-5;
    l.periodic = false;
    l.fibres = {{{1e-5 / 3, 1.1e-5}, 3.3e-6}, {{2.2e-5, 1.9e-5}, 3.2e-6 / 3}};
    const fs::path path = out_dir() / "fibres.csv";
    write_fibres_csv(l, path);
    const FibreLayout r = read_fibres_csv(path, l.box);
    REQUIRE(r.fibres.size() == 2);
    for (std::size_t i = 0; i < 2; ++i) {
        CHECK(same_bits(r.fibres[i].centre.x(), l.fibres[i].centre.x()));
        CHECK(same_bits(r.fibres[i].radius, l.fibres[i].radius));
    }
    CHECK_FALSE(r.periodic);
    io::write_file_atomically(path, "x_m,y_m,radius_m\n1e-6,2e-6,3e-6\n1e-6,x,3e-6\n");
    try {
        read_fibres_csv(path, l.box);
        FAIL("no exception");
    } catch (const PackingFileError& e) {
        CHECK(e.line() == 3);
        CHECK(contains(e.what(), "field 2 is not a finite number"));
    }
}
