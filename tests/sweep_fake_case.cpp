// A stand-in for an example program, for the sweep tests: writes a summary.json that
// depends only on its arguments, or fails in the way it is told to.
//   sweep_fake_case --out DIR --x NUMBER [--mode ok|fail|abort|incomplete|truncated|no-summary|nan]
//                   [--counter FILE] [--sleep-ms N] [--report-env 1]
// --counter appends one line per run, so a test can tell which cases ran again;
// --report-env adds the OMP_NUM_THREADS it was given and whether it saw OMPI_ variables.
#include "crackle/io/json.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

int main(int argc, char** argv) {
    std::string out, mode = "ok", counter;
    double x = 0.0;
    int sleep_ms = 0;
    bool report_env = false;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string k = argv[i], v = argv[i + 1];
        if (k == "--out") out = v;
        else if (k == "--x") x = std::stod(v);
        else if (k == "--mode") mode = v;
        else if (k == "--counter") counter = v;
        else if (k == "--sleep-ms") sleep_ms = std::stoi(v);
        else if (k == "--report-env") report_env = v == "1";
        else {
            std::fprintf(stderr, "sweep_fake_case: unknown option %s\n", k.c_str());
            return 2;
        }
    }
    if (out.empty()) {
        std::fprintf(stderr, "sweep_fake_case: --out is required\n");
        return 2;
    }
    if (!counter.empty()) std::ofstream(counter, std::ios::app) << out << "\n";
    std::printf("fake case x=%g mode=%s\n", x, mode.c_str());
    std::fflush(stdout);  // keep the log in the order things happened
    std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms));
    if (mode == "fail") {
        std::fprintf(stderr, "fake failure: x=%g is out of range\n", x);
        return 3;
    }
    if (mode == "abort") {
        std::fprintf(stderr, "fake crash\n");
        std::fflush(stderr);
        std::abort();
    }
    if (mode == "no-summary") return 0;
    const auto path = std::filesystem::path(out) / "summary.json";
    if (mode == "truncated") {  // what a run killed mid-write would leave without atomic writes
        std::ofstream(path) << "{\n  \"x\": " << x << ",\n  \"squ";
        return 0;
    }
    crackle::io::JsonSummary s;
    s.set("x", x).set("square", mode == "nan" ? NAN : x * x).set("label", "x=" + std::to_string(x)).set("tenth", x / 10.0);
    s.set("wall_s", 1e-3 * sleep_ms + 1e-9 * static_cast<double>(std::chrono::steady_clock::now().time_since_epoch().count() % 1000));
    if (report_env) {
        const char* omp = std::getenv("OMP_NUM_THREADS");
        s.set("omp_num_threads", omp ? omp : "unset");
        s.set("saw_ompi_variable", std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr);
    }
    s.set("complete", mode != "incomplete");
    s.write(path);
    return 0;
}
