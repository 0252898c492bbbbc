#pragma once
// Numerical stress cases (docs/reliability.md), shared by bench/stability (--stress, the table in
// docs/reliability.md) and tests/test_stability.cpp (each case ends as the table says).
//
// Scene: an RVE-like bonded hexagonal patch, a central "fibre" (phase 1) in a "matrix"
// (phase 0): parallel bonds matrix-matrix kn and fibre-fibre 24 kn, the softening interface
// across phases as stiff as the fibre, fibre discs 1.5x as dense; the full composition adds
// frictional contact. Undamped, so nothing hides a growing mode. Each case ends in one of:
//   stable    ran its steps, total energy within `energy_bound` (10) x its start
//   refused   the API threw InvalidArgument before the first step (the message is kept)
//   detected  the engine threw InstabilityError (step and message kept)
//   DRIFT     energy grew past the bound and nothing stopped it: the outcome that must not occur
#include "crackle/crackle.hpp"
#include "crackle/law/softening_interface.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace crackle::stress {

constexpr double radius = 0.5e-6, matrix_density = 1200.0, kn_matrix = 2e9, contrast = 24.0;
constexpr double energy_bound = 10.0;  // as bench/stability: bounded, not growing

using Full = Model<Dim<2>, storage::SoA, neighbour::CellList,
                   Laws<law::LinearContact, law::ParallelBond, law::SofteningInterface>, integrate::Leapfrog<damping::None>>;
// Bonds only: no contact rebuild ever re-checks the step, so masses can be scaled to probe past dt_c.
using Bonded = Model<Dim<2>, storage::SoA, neighbour::None, Laws<law::ParallelBond, law::SofteningInterface>,
                     integrate::Leapfrog<damping::None>>;
using ContactOnly =
    Model<Dim<2>, storage::SoA, neighbour::CellList, Laws<law::LinearContact>, integrate::Leapfrog<damping::None>>;

struct Outcome {
    std::string kind = "stable";
    std::int64_t step = -1;  // detected: the step of the InstabilityError
    std::string message;
    double max_energy_ratio = 0.0;  // max E / E0 over the run
};

struct Row {
    std::string scene, setting;
    Outcome outcome;
};

template <class M>
M make_rve_like(int n) {
    law::BondMaterial matrix, fibre;
    matrix.normal_stiffness = kn_matrix;
    matrix.stiffness_ratio = 2.5;
    fibre = matrix;
    fibre.normal_stiffness = contrast * kn_matrix;
    law::InterfaceMaterial iface;
    iface.normal_stiffness = contrast * kn_matrix;
    iface.stiffness_ratio = 2.5;
    iface.peak_tensile_force = iface.peak_shear_force = 1e3;  // N: never reached here
    law::ParallelBond pb;
    pb.set_material(0, 0, matrix);
    pb.set_material(1, 1, fibre);
    law::SofteningInterface si;
    si.set_material(0, 1, iface);
    M m = [&] {
        if constexpr (M::has_contacts) return M(law::LinearContact({kn_matrix, kn_matrix / 2.5, 0.5}), pb, si);
        else return M(pb, si);
    }();
    const auto lat = specimen::make_hex_lattice({n, n, radius, matrix_density, 0});
    Vec<2> c = Vec<2>::Zero();
    for (const auto& x : lat.positions) c += x;
    c /= static_cast<double>(lat.positions.size());
    std::vector<std::uint16_t> phase;
    for (const auto& x : lat.positions) {
        const bool in_fibre = (x - c).norm() < 0.3 * lat.width();
        phase.push_back(in_fibre ? 1 : 0);
        m.add_particle({x, radius, in_fibre ? 1.5 * matrix_density : matrix_density, phase.back()});
    }
    for (const auto& [i, j] : lat.neighbours) {
        if (phase[i] == phase[j]) m.template bond<law::ParallelBond>(i, j);
        else m.template bond<law::SofteningInterface>(i, j);
    }
    return m;
}

template <class M>
double total_energy(const M& m) {
    return measure::kinetic_energy(m) + measure::strain_energy(m);
}

// Runs `steps` steps and classifies the end; e0 is the energy everything is measured against.
template <class M>
Outcome run_and_judge(M& m, std::int64_t steps, double e0) {
    Outcome o;
    try {
        for (std::int64_t s = 0; s < steps; ++s) {
            m.step();
            if (s % 10 == 9) o.max_energy_ratio = std::max(o.max_energy_ratio, total_energy(m) / e0);
        }
    } catch (const InstabilityError& e) {
        o.kind = "detected", o.step = e.step(), o.message = e.what();
        return o;
    }
    if (!(o.max_energy_ratio <= energy_bound)) o.kind = "DRIFT";
    return o;
}

// Small random velocities and spins on every particle: free vibration of the whole patch.
template <class M>
double shake(M& m) {
    std::mt19937_64 g(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto& p = m.particles();
    for (std::size_t i = 0; i < m.size(); ++i) {
        p.velocity[i] = 1e-3 * Vec<2>{u(g), u(g)};
        p.spin[i] = 1e-3 / radius * u(g);
    }
    return measure::kinetic_energy(m);
}

// dt = f x dt_c through the public API (default safety 0.8), with or without density scaling.
inline Outcome sweep_case(int n, double f, bool density_scaling, std::int64_t steps) {
    Full m = make_rve_like<Full>(n);
    const double dc = m.critical_time_step().dt;
    try {
        const auto r = m.set_time_step(f * dc, {.safety = 0.8, .density_scaling = density_scaling});
        const double e0 = shake(m);  // after the masses are scaled
        Outcome o = run_and_judge(m, steps, e0);
        if (r.density_scaled)
            o.message = fmt::format("{} particles' masses scaled, up to {:.3g}x", r.scaled_particles, r.max_mass_factor);
        return o;
    } catch (const InvalidArgument& e) {
        return {"refused", -1, e.what(), 0.0};
    }
}

// dt = f x dt_c past what the API allows: dt = dt_c and every mass / f^2, the same discrete
// dynamics in units of the step (bench/stability.cpp's header explains it).
inline Outcome probe_case(int n, double f, std::int64_t steps) {
    Bonded m = make_rve_like<Bonded>(n);
    const double dc = m.critical_time_step().dt;
    m.set_time_step(dc, {.safety = 1.0, .density_scaling = false});
    for (std::size_t i = 0; i < m.size(); ++i) m.particles().scale_inertia(i, 1.0 / (f * f));
    const double e0 = shake(m);
    return run_and_judge(m, steps, e0);
}

struct Limit {
    double computed_dt = 0.0, measured_f = 0.0, first_unstable_f = 0.0;
};
// Bisection for the largest stable f between 1 (stable) and 8 (unstable).
inline Limit measured_limit(int n, std::int64_t steps, int refine) {
    Limit l;
    l.computed_dt = make_rve_like<Bonded>(n).critical_time_step().dt;
    double lo = 1.0, hi = 8.0;
    for (int k = 0; k < refine; ++k) {
        const double mid = 0.5 * (lo + hi);
        (probe_case(n, mid, steps).kind == "stable" ? lo : hi) = mid;
    }
    l.measured_f = lo, l.first_unstable_f = hi;
    return l;
}

// A contact-only hexagonal packing squeezed so neighbours overlap by `overlap` x 2r, released.
inline Outcome overlap_case(double overlap, std::int64_t steps) {
    ContactOnly m(law::LinearContact({kn_matrix, kn_matrix / 2.5, 0.5}));
    const auto lat = specimen::make_hex_lattice({10, 10, radius, matrix_density, 0});
    try {
        const double squeeze = overlap >= 1.0 ? 1.0 : 1.0 - overlap;  // 1: one extra disc on another
        for (const auto& x : lat.positions) m.add_particle({squeeze * x, radius, matrix_density});
        if (overlap >= 1.0) m.add_particle({lat.positions[0], radius, matrix_density});  // coincides with one
        m.use_critical_fraction(0.5);
        m.compute_forces();
    } catch (const InvalidArgument& e) {
        return {"refused", -1, e.what(), 0.0};
    }
    return run_and_judge(m, steps, total_energy(m));
}

// A patch stretched 0.1 % between its held top and bottom rows, then every bond and interface
// crossing a band two discs high at mid-height cut at once; undamped, with contact.
inline Outcome cascade_case(int n, std::int64_t steps, std::size_t* cut = nullptr) {
    Full m = make_rve_like<Full>(n);
    auto& p = m.particles();
    double ylo = INFINITY, yhi = -INFINITY;
    for (const auto& x : p.position) ylo = std::min(ylo, x.y()), yhi = std::max(yhi, x.y());
    const double mid = 0.5 * (ylo + yhi);
    for (std::size_t i = 0; i < m.size(); ++i) {
        p.position[i].y() = mid + 1.001 * (p.position[i].y() - mid);
        if (p.position[i].y() < ylo + radius || p.position[i].y() > yhi - radius) p.fixity[i] = fix_all;
    }
    m.rebuild();
    m.use_critical_fraction(0.5);
    std::size_t n_cut = 0;
    auto cut_band = [&](auto& set) {
        for (std::size_t k = 0; k < set.size(); ++k) {
            const double y = 0.5 * (p.position[set.first[k]].y() + p.position[set.second[k]].y());
            if (std::abs(y - mid) < 2.0 * radius && !set.removed[k]) set.mark_removed(k), ++n_cut;
        }
    };
    cut_band(m.pair_set<law::ParallelBond>());
    cut_band(m.pair_set<law::SofteningInterface>());
    if (cut) *cut = n_cut;
    m.compute_forces();  // the strain energy the rest of the patch holds, after the cut
    return run_and_judge(m, steps, total_energy(m));
}

// Every case, as the rows of docs/reliability.md's stability table.
inline std::vector<Row> all_cases(int n, std::int64_t steps, Limit& limit) {
    std::vector<Row> rows;
    for (const double f : {0.5, 0.8, 0.9, 1.5, 3.0})
        rows.push_back({"RVE-like, contact", fmt::format("dt = {} dt_c", f), sweep_case(n, f, false, steps)});
    for (const double f : {1.5, 3.0, 10.0})
        rows.push_back({"RVE-like, contact", fmt::format("dt = {} dt_c, density scaling", f), sweep_case(n, f, true, steps)});
    limit = measured_limit(n, steps, 10);
    for (const double f : {limit.measured_f, 1.05 * limit.first_unstable_f, 2.0 * limit.first_unstable_f})
        rows.push_back({"RVE-like, bonds (mass-scaled probe)", fmt::format("dt = {:.3f} dt_c", f), probe_case(n, f, steps)});
    for (const double d : {0.1, 0.5, 0.9, 1.0})
        rows.push_back({"contact packing, released",
                        d < 1.0 ? fmt::format("overlap {} x 2r", d) : std::string("one disc coinciding with another"),
                        overlap_case(d, steps)});
    std::size_t cut = 0;
    auto o = cascade_case(n, steps, &cut);
    rows.push_back({"RVE-like stretched 0.1 %", fmt::format("{} bonds across a band cut at once", cut), o});
    return rows;
}

inline std::string markdown(const std::vector<Row>& rows, const Limit& l, std::int64_t steps) {
    std::string t = fmt::format("Computed critical step of the RVE-like patch (bonds): dt_c = {:.4g} s; measured "
                                "limit {:.3f} dt_c (stable) to {:.3f} dt_c (unstable) over {} undamped steps.\n\n",
                                l.computed_dt, l.measured_f, l.first_unstable_f, steps);
    t += "| scene | setting | outcome | step | max E/E0 | message |\n|---|---|---|---|---|---|\n";
    for (const auto& r : rows) {
        const auto& o = r.outcome;
        std::string msg = o.message;
        for (char& c : msg)
            if (c == '|') c = '/';
        t += fmt::format("| {} | {} | {} | {} | {} | {} |\n", r.scene, r.setting, o.kind, o.step >= 0 ? fmt::format("{}", o.step) : "",
                         o.max_energy_ratio > 0.0 ? fmt::format("{:.3g}", o.max_energy_ratio) : std::string(), msg);
    }
    return t;
}

}  // namespace crackle::stress
