// The transverse failure envelope of fibre RVEs (paper 5.1, Figs 17-22) as a sweep over its own
// cases: stage 1 runs C1 tension, C2 (pure) shear and C3 compression of each RVE; stage 2 places
// path A (tau23 = k St held, tension) and path B (sigma22 = -k Yc held, shear) from that RVE's
// strengths. Cases run as worker processes (--workers) or MPI ranks; rerun to resume. Writes
// envelope.csv, criteria.csv, envelope.svg, Fig 21-22 bar charts, summary.json, DIR/<case>/
// (--compare-paths: stage 3, proportional loading through each path-A/B point, paths.csv). RVEs
// from the calibrated materials (--parameters, --sigma0), named with digests in settings.txt.
//   biaxial_envelope --quick --out out/envelope_quick          (30 um RVE #1, 7 points)
//   biaxial_envelope --paper --seeds 3 --out out/envelope      (63 um RVEs #1-#3, 13 points each)
#include "crackle/experiment/converged_settings.hpp"
#include "crackle/experiment/envelope_case.hpp"
#include "crackle/experiment/envelope_sweep.hpp"

#include "support/cli.hpp"
#include "support/materials.hpp"
#include "support/run.hpp"

#include <chrono>
#include <numeric>
#include <optional>

using namespace crackle;
using namespace crackle::experiment;

namespace {
struct Settings {
    double size_um = 30.0, rate = 2e-4, dt_factor = 2.0;
    double shear_rate = 0.0;   // C2's rate, and path A's unless path_a_rate (experiment::case_rate); 0: rate
    double path_a_rate = 0.0;  // path A's rate; 0: shear_rate
    std::uint64_t seed = 1, seeds = 1;
    examples::MaterialsOptions materials;
    std::string text(const specimen::RveSpec& spec) const {
        // Named only when it differs: a sweep at one rate keeps the settings text it had. "path_a":
        // a folder whose path-A cases ran at --rate (before path A had its own --path-a-rate) is not taken for this one.
        const auto rates = rate_of(BiaxialPath::shear) != rate || rate_of(BiaxialPath::path_a) != rate
                            ? fmt::format(" shear_rate {} path_a_rate {}", rate_of(BiaxialPath::shear), rate_of(BiaxialPath::path_a))
                            : "";
        return fmt::format("size_um {} rate {}{} dt_factor {} seed {} seeds {} {}", size_um, rate, rates, dt_factor, seed, seeds,
                           examples::materials_text(spec));
    }
    double rate_of(BiaxialPath p) const { return case_rate(p, rate, shear_rate, path_a_rate); }
};

void add_settings(CLI::App& app, Settings& s) {
    app.add_option("--size-um", s.size_um, "side of the square RVE (um)")->check(examples::number_in(10.0, 200.0));
    app.add_option("--rate", s.rate, "loading rate: strain per elastic wave transit")->check(examples::number_in(1e-7, 1e-2));
    app.add_option("--shear-rate", s.shear_rate, "rate of C2 (pure shear), and of path A unless --path-a-rate; 0: --rate "
                                                 "(--paper: 1.11e-5, where C2 converges)")
        ->check(examples::number_in(0.0, 1e-2));
    app.add_option("--path-a-rate", s.path_a_rate, "rate of the path-A cases (shear held, then tension); 0: --shear-rate "
                                                   "(--paper: 3.7e-6)")
        ->check(examples::number_in(0.0, 1e-2));
    app.add_option("--dt-factor", s.dt_factor, "time step / critical (density scaling above 0.8)")->check(examples::number_in(0.05, 4.0));
    examples::add_materials_options(app, s.materials);
}

specimen::RveSpec rve_spec(const Settings& s, std::uint64_t seed) {
    specimen::RveSpec spec;
    spec.box = s.size_um * 1e-6, spec.seed = seed;
    // Porosity as packed by default (0.16, as the calibration): sigma0 releases its wall stress (63 um
    // RVE #1: 25.8 -> 1.06 MPa, no event as the walls back off); 0.17 did not settle at 63 um.
    examples::apply_materials(s.materials, spec);
    return spec;
}

int run_case(std::vector<std::string> args) {
    CLI::App app{"one biaxial case of the envelope", "biaxial_envelope"};
    Settings s;
    EnvelopeCase c;
    std::string path, out, drive = "automatic";
    int threads = crackle::default_threads();
    std::int64_t every = 0;
    add_settings(app, s);
    app.add_option("--checkpoint-every", every);
    for (auto* o : {app.add_option("--id", c.id), app.add_option("--path", path), app.add_option("--out", out)}) o->required();
    app.add_option("--target", c.target), app.add_option("--fraction", c.fraction), app.add_option("--seed", c.seed);
    app.add_option("--threads", threads);
    app.add_option("--proportional-drive", drive, "proportional: the stress driven (automatic, normal, shear)");
    std::vector<char*> argv{const_cast<char*>("biaxial_envelope")};
    for (auto& a : args) argv.push_back(a.data());
    return examples::run_main(static_cast<int>(argv.size()), argv.data(), app, [&] {
        c.path = parse_biaxial_path(path);
        // The sweep owns the case folder (its log.txt is there already): no RunFolder here. A case
        // run by hand may name a folder that does not exist yet.
        std::filesystem::create_directories(out);
        const auto spec = rve_spec(s, c.seed);
        BiaxialTest test{.strain_per_transit = s.rate, .dt_factor = s.dt_factor};
        test.proportional_drive = parse_proportional_drive(drive);
        test.checkpoint = examples::case_checkpoint(out, every);  // the case in flight when the sweep was killed
        std::optional<specimen::Rve> rve;
        auto run = [&] {
            rve.emplace(specimen::make_rve(spec));
            rve->model.set_threads(threads);
            return run_envelope_case(*rve, c, test, out);
        };
        EnvelopeCaseRun r;
        try {
            r = run();
        } catch (const io::CheckpointError& e) {  // read whole but not this case's: start it again
            if (test.checkpoint.resume_from.empty()) throw;
            fmt::print(stderr, "{}: {}: the case starts again\n", c.id, e.what());
            test.checkpoint.resume_from.clear();
            r = run();
        }
        if (r.result.interrupted) {
            io::JsonSummary js;
            js.set("complete", false).set("failure", fmt::format("interrupted by a signal at step {}; rerun the sweep "
                                                                 "to continue from {}", rve->model.step_count(),
                                                                 test.checkpoint.file.string()));
            js.write(std::filesystem::path(out) / "summary.json");
            throw examples::RunFailed(fmt::format("{}: interrupted; its checkpoint continues it", c.id));
        }
        if (r.result.resumed_from_step >= 0) fmt::print("{}: resumed from step {}\n", c.id, r.result.resumed_from_step);
        auto js = envelope_case_summary(r);
        js.set("resumed_from_step", r.result.resumed_from_step);
        examples::set_thread_summary(js, threads);
        examples::set_materials_summary(js, spec, *rve);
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
    bool quick = false, paper = false, tiny = false, compare_paths = false;
    unsigned workers = 0;
    std::int64_t every = 0;
    app.add_flag("--quick", quick, "30 um RVE, 7 points, rate 2e-4 per transit (the default)");
    app.add_flag("--paper", paper, "63 um RVE, 13 points as Fig 18, rate 3.33e-5 per transit (C2: 1.11e-5, path A: 3.7e-6), dt factor 1");
    app.add_flag("--tiny", tiny)->group("");  // the ctest's: 15 um, 5 points
    app.add_flag("--compare-paths", compare_paths, "then proportional loading along the ray through each path-A and "
                                                   "path-B point (paths.csv: the loading paths at the same points)");
    add_settings(app, s);
    app.add_option("--seeds", s.seeds, "RVEs #seed .. #seed+N-1, each its own envelope")->check(CLI::Range(1, 100));
    app.add_option("--workers", workers, "cases at a time (default: one per core; under mpirun one per rank)");
    app.add_option("--checkpoint-every", every, "each case's state every N steps in its folder, so that a rerun of a "
                                                "killed sweep continues the cases in flight (0: only on SIGINT/SIGTERM)")
        ->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 62));
    examples::add_common_options(app, c);
    app.get_option("--threads")->description("threads of each case's step loop (default: cores / workers)");
    return examples::run_main(argc, argv, app, [&] {
        if (quick + paper + tiny > 1) throw InvalidArgument("--quick, --paper and --tiny: give one of them");
        auto plan = paper ? EnvelopePlan::paper() : tiny ? EnvelopePlan{{0.3}, {0.3}} : EnvelopePlan::quick();
        plan.compare_paths = compare_paths;
        if (app.count("--size-um") == 0) s.size_um = paper ? 63.0 : tiny ? 15.0 : 30.0;
        // --paper at rates checked at 63 um (docs/envelope.md): 3x slower moves C1 by 0.7 %, C3
        // by 0.3 % and B0.2 by 0.6 % at 3.33e-5, but C2 by 6.6 % (1.11e-5 is within 1 % of 9x
        // slower) and A0.55 by 13 %; A0.8 moved 31 % from 1.11e-5 to 3.7e-6. So C2 runs at
        // 1.11e-5 and path A at 3.7e-6. --quick stays fast.
        if (app.count("--rate") == 0 && paper) s.rate = 3.33e-5;
        if (app.count("--shear-rate") == 0 && paper) s.shear_rate = 1.11e-5;
        if (app.count("--path-a-rate") == 0 && paper) s.path_a_rate = 3.7e-6;
        if (app.count("--dt-factor") == 0 && paper) s.dt_factor = 1.0;
        s.seed = c.seed;
        examples::check_seed_range(s.seed, s.seeds);
        const auto unchecked = outside_converged_settings(EnvelopeRates{s.rate, s.rate_of(BiaxialPath::shear),
                                                                        s.rate_of(BiaxialPath::path_a), s.dt_factor});
        if (sweep::is_lead_process())
            for (const auto& line : unchecked) fmt::print(stderr, "note: {}\n", line);
        // Resolved once here (a bad folder is refused before any case runs); the cases get it absolute.
        s.materials.parameters = std::filesystem::absolute(s.materials.dir()).lexically_normal().string();
        const auto spec = rve_spec(s, s.seed);
        const auto ma = examples::materials_args(s.materials);
        const auto t0 = std::chrono::steady_clock::now();
        const std::filesystem::path dir = c.out;
        auto lock = sweep::claim_folder(dir, s.text(spec), {{"--parameters", s.materials.dir()}});
        auto args_of = [&](const EnvelopeCase& e) {
            std::vector<std::string> a{"--id", e.id, "--path", to_string(e.path), "--target", fmt::format("{}", e.target),
                                       "--fraction", fmt::format("{}", e.fraction), "--seed", std::to_string(e.seed),
                                       "--size-um", fmt::format("{}", s.size_um), "--rate", fmt::format("{}", s.rate_of(e.path)),
                                       "--dt-factor", fmt::format("{}", s.dt_factor), "--checkpoint-every",
                                       std::to_string(every), "--out", "{out}"};
            return a.insert(a.end(), ma.begin(), ma.end()), a;
        };
        sweep::Options opt;
        opt.keep_on_rerun = {examples::checkpoint_file, experiment::start_checkpoint(examples::checkpoint_file).string()};
        opt.volatile_keys.push_back("resumed_from_step");
        // Not every case has a crack band or a held stress to measure.
        opt.may_be_empty = {"crack_angle_deg", "held_worst_relative", "held_error_at_peak"};
        opt.workers = workers, opt.threads_per_case = app.count("--threads") ? static_cast<unsigned>(c.threads) : 0u;
        if (!c.quiet) opt.on_progress = sweep::progress_printer(stdout);
        std::vector<std::uint64_t> seeds(s.seeds);
        std::iota(seeds.begin(), seeds.end(), s.seed);  // RVEs #seed .. #seed+N-1
        auto env = run_envelope_sweep(dir, seeds, plan, args_of, opt);
        io::JsonSummary settings;
        settings.set("size_um", s.size_um).set("seeds", s.seeds).set("converged_settings", unchecked.empty());
        examples::set_materials_summary(settings, spec);
        const auto title = fmt::format("{:g} um RVE #{}{}", s.size_um, s.seed, s.seeds > 1 ? fmt::format("-#{}", s.seed + s.seeds - 1) : "");
        const auto js = envelope_summary(dir, env, std::move(settings), title,
                                         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        if (sweep::is_lead_process()) js.write(dir / "summary.json"), fmt::print("wrote {}: {} of {} cases\n", c.out, env.points.size(), env.cases);
        lock.remove_marker();
        if (!env.problems.empty())
            throw examples::RunFailed(fmt::format("{} problem(s), first: {}", env.problems.size(), env.problems.front()));
    });
}
