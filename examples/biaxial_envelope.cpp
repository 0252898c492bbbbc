// The transverse failure envelope of fibre RVEs (paper 5.1, Figs 17-22) as a sweep over its own
// cases: stage 1 runs C1 tension, C2 shear and C3 compression of each RVE; stage 2 places path A
// (tau23 = k St held, tension) and path B (sigma22 = -k Yc held, shear) from that RVE's stage-1
// strengths. Cases run as worker processes (--workers) or over MPI ranks (mpirun). Rerun with
// the same options and folder to resume: finished cases are skipped. Writes into DIR
//   envelope.csv, criteria.csv (Hashin, Puck from this run's Yt, Yc, St, p 0.22), envelope.svg,
//   debonds.svg, matrix_cracks.svg (+png), summary.json, the sweep's table.csv, and per case
//   DIR/<case>/ summary.json, curve.csv, damage.svg.
// RVEs from the calibrated materials (--parameters, default data/parameters) with sigma_0
// (--sigma0, default 1 MPa) installed before bonding; settings.txt names both files and their
// digests, so a rerun into the same folder with other materials is refused.
//   biaxial_envelope --quick --out out/envelope_quick          (30 um RVE #1, 7 points)
//   biaxial_envelope --paper --seeds 3 --out out/envelope      (63 um RVEs #1-#3, 13 points each)
#include "crackle/experiment/envelope_case.hpp"
#include "crackle/experiment/envelope_sweep.hpp"

#include "support/cli.hpp"
#include "support/materials.hpp"
#include "support/run.hpp"

#include <chrono>
#include <numeric>

using namespace crackle;
using namespace crackle::experiment;

namespace {
struct Settings {
    double size_um = 30.0, rate = 2e-4, dt_factor = 2.0;
    std::uint64_t seed = 1, seeds = 1;
    examples::MaterialsOptions materials;
    // With the materials' files and digests: a rerun with other materials is refused too.
    std::string text(const specimen::RveSpec& spec) const {
        return fmt::format("size_um {} rate {} dt_factor {} seed {} seeds {} {}", size_um, rate, dt_factor, seed, seeds,
                           examples::materials_text(spec));
    }
};

void add_settings(CLI::App& app, Settings& s) {
    app.add_option("--size-um", s.size_um, "side of the square RVE (um)")->check(examples::number_in(10.0, 200.0));
    app.add_option("--rate", s.rate, "loading rate: strain per elastic wave transit")->check(examples::number_in(1e-7, 1e-2));
    app.add_option("--dt-factor", s.dt_factor, "time step / critical (density scaling above 0.8)")->check(examples::number_in(0.05, 4.0));
    examples::add_materials_options(app, s.materials);
}

specimen::RveSpec rve_spec(const Settings& s, std::uint64_t seed) {
    specimen::RveSpec spec;
    spec.box = s.size_um * 1e-6, spec.seed = seed;
    spec.packing.porosity = 0.17;  // docs/rve_experiments.md: at 0.16 the packing walls lock in ~59 MPa
    examples::apply_materials(s.materials, spec);
    return spec;
}

int run_case(std::vector<std::string> args) {
    CLI::App app{"one biaxial case of the envelope", "biaxial_envelope"};
    Settings s;
    EnvelopeCase c;
    std::string path, out;
    int threads = examples::default_threads();
    add_settings(app, s);
    app.add_option("--id", c.id)->required();
    app.add_option("--path", path)->required();
    app.add_option("--target", c.target);
    app.add_option("--fraction", c.fraction);
    app.add_option("--seed", c.seed);
    app.add_option("--out", out)->required();
    app.add_option("--threads", threads);
    std::vector<char*> argv{const_cast<char*>("biaxial_envelope")};
    for (auto& a : args) argv.push_back(a.data());
    return examples::run_main(static_cast<int>(argv.size()), argv.data(), app, [&] {
        c.path = parse_biaxial_path(path);
        // The sweep owns the case folder (its log.txt is there already): no RunFolder here.
        const auto spec = rve_spec(s, c.seed);
        auto rve = specimen::make_rve(spec);
        rve.model.set_threads(threads);
        const auto r = run_envelope_case(rve, c, {.strain_per_transit = s.rate, .dt_factor = s.dt_factor}, out);
        auto js = envelope_case_summary(r);
        examples::set_materials_summary(js, spec, rve);
        js.write(std::filesystem::path(out) / "summary.json");
        fmt::print("{}: sigma22 {:.2f} MPa, tau23 {:.2f} MPa, {} steps, {:.1f} s\n", c.id, r.point.sigma22 * 1e-6,
                   r.point.tau23 * 1e-6, r.result.steps, r.result.wall_seconds);
        if (!r.result.complete) throw examples::RunFailed(fmt::format("{}: target missed (see summary.json)", c.id));
    });
}

}  // namespace

int main(int argc, char** argv) {
    if (auto args = sweep::case_invocation(argc, argv)) return run_case(*args);
    CLI::App app{"Transverse failure envelope of fibre RVEs (paper 5.1, Fig 18) as a resumable sweep", "biaxial_envelope"};
    Settings s;
    examples::CommonOptions c{.out = "out/biaxial_envelope"};
    bool quick = false, paper = false, tiny = false;
    unsigned workers = 0;
    app.add_flag("--quick", quick, "30 um RVE, 7 points, rate 2e-4 per transit (the default)");
    app.add_flag("--paper", paper, "63 um RVE, 13 points as Fig 18, rate 5e-5 per transit");
    app.add_flag("--tiny", tiny)->group("");  // the ctest's: 15 um, 5 points
    add_settings(app, s);
    app.add_option("--seeds", s.seeds, "RVEs #seed .. #seed+N-1, each its own envelope")->check(CLI::Range(1, 100));
    app.add_option("--workers", workers, "cases at a time (default: one per core; under mpirun one per rank)");
    examples::add_common_options(app, c);
    app.get_option("--threads")->description("threads of each case's step loop (default: cores / workers)");
    return examples::run_main(argc, argv, app, [&] {
        if (quick + paper + tiny > 1) throw InvalidArgument("--quick, --paper and --tiny: give one of them");
        auto plan = paper ? EnvelopePlan::paper() : tiny ? EnvelopePlan{{0.3}, {0.3}} : EnvelopePlan::quick();
        if (app.count("--size-um") == 0) s.size_um = paper ? 63.0 : tiny ? 15.0 : 30.0;
        if (app.count("--rate") == 0 && paper) s.rate = 5e-5;  // slower: docs/rve_experiments.md, 12 % per 3x in rate
        s.seed = c.seed;
        // Resolved once here (a bad folder is refused before any case runs); the cases get it absolute.
        s.materials.parameters = std::filesystem::absolute(s.materials.dir()).lexically_normal().string();
        const auto spec = rve_spec(s, s.seed);
        const auto t0 = std::chrono::steady_clock::now();
        const std::filesystem::path dir = c.out;
        claim_envelope_folder(dir, s.text(spec));
        auto args_of = [&](const EnvelopeCase& e) {
            return std::vector<std::string>{"--id", e.id, "--path", to_string(e.path), "--target", fmt::format("{}", e.target),
                                            "--fraction", fmt::format("{}", e.fraction), "--seed", std::to_string(e.seed),
                                            "--size-um", fmt::format("{}", s.size_um), "--rate", fmt::format("{}", s.rate),
                                            "--dt-factor", fmt::format("{}", s.dt_factor), "--parameters",
                                            s.materials.parameters, "--sigma0", fmt::format("{}", s.materials.sigma0),
                                            "--out", "{out}"};
        };
        sweep::Options opt;
        opt.workers = workers;
        if (app.count("--threads")) opt.threads_per_case = static_cast<unsigned>(c.threads);
        if (!c.quiet) opt.on_progress = sweep::progress_printer(stdout);
        std::vector<std::uint64_t> seeds(s.seeds);
        std::iota(seeds.begin(), seeds.end(), s.seed);
        auto env = run_envelope_sweep(dir, seeds, plan, args_of, opt);
        auto& [pts, problems, cases] = env;
        io::JsonSummary js;
        js.set("cases", cases).set("points", pts.size()).set("size_um", s.size_um).set("seeds", s.seeds);
        js.set("matrix_file", spec.materials.matrix_file).set("fibre_file", spec.materials.fibre_file);
        js.set("sigma0_Pa", s.materials.sigma0);
        if (std::any_of(pts.begin(), pts.end(), [](const EnvelopePoint& p) { return p.uniaxial(); })) try {
                const auto st = uniaxial_strengths(pts);
                js.set("Yt_Pa", st.Yt).set("Yc_Pa", st.Yc).set("St_Pa", st.St);
                if (is_lead_process())
                    write_envelope_files(dir, pts, st, fmt::format("{:g} um RVE #{}{}", s.size_um, s.seed,
                                                                   s.seeds > 1 ? fmt::format("-#{}", s.seed + s.seeds - 1) : ""));
            } catch (const InvalidArgument& e) {
                problems.push_back(e.what());
            }
        js.set("wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        js.set("complete", problems.empty());
        for (std::size_t i = 0; i < problems.size(); ++i) js.set(fmt::format("problem_{}", i + 1), problems[i]);
        if (is_lead_process()) js.write(dir / "summary.json"), fmt::print("wrote {}: {} of {} cases\n", c.out, pts.size(), cases);
        if (!problems.empty()) throw examples::RunFailed(fmt::format("{} problem(s), first: {}", problems.size(), problems.front()));
    });
}
