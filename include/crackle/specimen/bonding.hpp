#pragma once
// Bonding a packing (paper sections 2-3): a parallel bond on every contact and near-contact, in
// parallel with the linear contact, after the packing is in equilibrium.
//  - Which pairs: gap < gap_ratio x the smaller radius (contacts have gap < 0). A jammed disc
//    packing has a few % rattlers with no contact at all. A particle left with fewer than
//    `min_bonds` bonds is, by the rattler rule, either bonded to its nearest neighbours (within
//    one largest radius; reported as `extra_bonds`) so that no loose particle sits in the solid,
//    or dropped from the packing, repeatedly (drop_rattlers: what calibration samples do, since a
//    disc held by one bond swings about it, a mechanism and not elasticity).
//  - Locked-in forces (PFC's choice): the contacts keep the packing's overlaps and so their
//    forces; a bond starts unloaded at the current distance (ParallelBond's rest_distance).
//    Our contact force is absolute (kn x overlap), so a contact stiffer than in the packing
//    (fibre particles: 70 instead of 4 GPa) would push 17x harder the moment it is created,
//    and an interface as brittle as the paper's (elastic to 0.06 % strain) would fail at once.
//    So the specimen is first built unbonded in its final composition and materials, between
//    the packing's walls, and cycled to equilibrium (`presettle`); only then are the bonds made,
//    unloaded, on the settled positions. The bonded specimen is at rest from its first step.
//    Without walls (keep_walls = false) the walls are then removed and the specimen relaxes to
//    relax_ratio, its bonds taking up the locked-in contact forces (tension of the order of the
//    packing's wall stress).
// The model keeps dt = time_step_fraction x critical (recomputed on rebuilds), true masses.
#include "crackle/specimen/installed_stress.hpp"
#include "crackle/specimen/radius_expansion.hpp"
#include "crackle/law/parallel_bond.hpp"
#include "crackle/materials/paper.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <vector>

namespace crackle::specimen {

// What happens to a particle with fewer than min_bonds bonds.
enum class Rattlers {
    bond_to_neighbours,  // bonded to its nearest untaken neighbours
    drop,                // removed from the packing (drop_rattlers), repeatedly
};

struct BondingSpec {
    // The gap is measured on the radii as bonded, after sigma_0's shrink (installed_stress.hpp),
    // not on the packed radii: a shrink by 1 - m opens every gap by (1 - m)(r_i + r_j), so a
    // packing installed from a high stress loses its near contacts (30 um RVE #1 at porosity
    // 0.16: 38 MPa, m 0.9952, 6657 -> 6156 bonds; at the examples' 0.17: 1.75 MPa, m 0.99991,
    // 6551 -> 6547). Kept on purpose: the calibration samples were bonded the same way (matrix
    // m 0.9973, fibre 0.9955), and their parameters belong to that network; bonding the RVE by
    // the packed gaps alone would make it denser than what was calibrated. The shipped calibration
    // (data/parameters) was made at 0.05, wide enough that the shrink no longer decides which
    // pairs are bonded; with_materials (rve.hpp) sets a spec to its files' gap.
    double gap_ratio = 0.01;    // bond pairs with gap < this x min(r_i, r_j)
    int min_bonds = 2;          // the rattler rule applies below this
    Rattlers rattlers = Rattlers::bond_to_neighbours;
    bool walls = true;          // the packing's four walls in the model (false: a free specimen)
    bool presettle = true;      // cycle unbonded in the final materials before bonding (needs walls)
    // Then scale radii to sigma_0 on the walls (installed_stress.hpp). Off by default in the
    // library (RVE tests pin numbers without it); calibration and make_rve set 1 MPa.
    StressInstallation installed{.target = 0.0};
    bool keep_walls = true;     // the paper loads its specimens between walls
    double wall_stiffness = 0;  // N/m; 0: the particle kn of the matrix (2 E* t)
    double damping = 0.7;       // local damping alpha of the specimen
    double time_step_fraction = 0.8;
    double relax_ratio = 1e-3;  // relax after bonding until the unbalanced-force ratio is below this
    // More throws IterationLimitError. Only a run that would otherwise fail goes on longer, so
    // the limit moves no result: 20,000 stopped the 100 um RVE #3's unbonded presettle at an
    // unbalanced-force ratio of 1.07e-3 for 1e-3 (rve_study --paper).
    long relax_max_steps = 100000;
    long check_interval = 100;
    int threads = 1;               // for the settling cycles (the model keeps it)
};

struct BondingReport {
    std::size_t bonds = 0;          // all laws together
    std::size_t extra_bonds = 0;    // added for particles with fewer than min_bonds
    std::size_t unbonded = 0;       // particles with no bond at all (none within reach)
    double unbalanced_force_ratio = 0.0;  // of the bonded specimen, at the end
    long presettle_steps = 0;       // cycles unbonded in the final materials
    StressInstallReport installed;  // wall stress before/after installing sigma_0 (presettled only)
    long relax_steps = 0;           // cycles bonded (to check rest, or after the walls went)
};

// Micro-parameters of one bonded phase. Paper Table 2 gives k_n and k̄n in "GPa": read here as
// PFC5 deformability parameters, effective moduli E* (Pa): contact kn = E* t for equal radii
// (each particle's spring 2 E* t, in series, Eqs 3-4); bond k̄n = E*/(r_i + r_j), so k̄n A = E* t
// for equal radii. The calibration refits them. Defaults: the matrix column; strengths are
// placeholders for the calibration, sigma_c = tau_c (paper 3.3) = Y_mt of Table 1.
struct BondedMaterial {
    double contact_modulus = materials::matrix_table2.effective_modulus;  // Pa
    double contact_stiffness_ratio = materials::matrix_table2.stiffness_ratio;  // kn / ks
    double friction = 0.5;               // not in the paper [choice]
    double bond_modulus = materials::matrix_table2.effective_modulus;     // Pa
    double bond_stiffness_ratio = materials::matrix_table2.stiffness_ratio;
    double tensile_strength = materials::matrix_table1.tensile_strength;  // Pa
    double shear_strength = materials::matrix_table1.tensile_strength;    // Pa
    double radius_multiplier = 1.0;
    double density = materials::matrix_density;  // kg/m^3

    // The calibration's parameterisation (Eq 24): contacts and bonds share one modulus E_c,
    // one ratio α and one strength σ̄c = τ̄c.
    static BondedMaterial tied(double modulus, double ratio, double strength, double friction, double density) {
        BondedMaterial m;
        m.set_modulus(modulus);
        m.set_stiffness_ratio(ratio);
        m.set_bond_strength(strength);
        m.friction = friction;
        m.density = density;
        return m;
    }
    void set_modulus(double E) { contact_modulus = bond_modulus = E; }
    void set_stiffness_ratio(double a) { contact_stiffness_ratio = bond_stiffness_ratio = a; }
    void set_bond_strength(double s) { tensile_strength = shear_strength = s; }
    double particle_kn() const { return 2.0 * contact_modulus * Ball<2>::thickness; }  // N/m

    law::ContactMaterial contact() const {
        return {particle_kn(), particle_kn() / contact_stiffness_ratio, friction};
    }
    law::BondMaterial bond() const {
        law::BondMaterial b;
        b.effective_modulus = bond_modulus;
        b.stiffness_ratio = bond_stiffness_ratio;
        b.tensile_strength = tensile_strength;
        b.shear_strength = shear_strength;
        b.radius_multiplier = radius_multiplier;
        return b;
    }
};

using MatrixMaterial = BondedMaterial;

// Table 2, fibre column; strength and density: materials/paper.hpp (both assumed there).
inline BondedMaterial fibre_material() {
    BondedMaterial f;
    f.set_modulus(materials::fibre_table2.effective_modulus);
    f.set_stiffness_ratio(materials::fibre_table2.stiffness_ratio);
    f.set_bond_strength(materials::fibre_bond_strength);
    f.density = materials::fibre_density;
    return f;
}

// A matrix specimen: contact and parallel bond in parallel (paper section 2).
using MatrixModel = Model<Dim<2>, storage::SoA, neighbour::CellList, Laws<law::LinearContact, law::ParallelBond>,
                          integrate::Leapfrog<damping::Local>>;

namespace detail {
inline void validate(const BondingSpec& s) {
    require_non_negative("bonding gap_ratio", s.gap_ratio);
    if (s.min_bonds < 0) throw_invalid("bonding min_bonds", s.min_bonds, "must be >= 0");
    require_non_negative("bonding wall_stiffness", s.wall_stiffness);
    require_in_range("bonding damping", s.damping, 0.0, 1.0);
    require_in_range("bonding time_step_fraction", s.time_step_fraction, 1e-3, 1.0);
    require_positive("bonding relax_ratio", s.relax_ratio);
    if (s.relax_max_steps < 0) throw_invalid("relax_max_steps", static_cast<double>(s.relax_max_steps), "must be >= 0");
    if (s.check_interval < 1) throw_invalid("bonding check_interval", static_cast<double>(s.check_interval), "must be >= 1");
    if (s.threads < 1) throw_invalid("bonding threads", s.threads, "must be >= 1");
    if (s.presettle && !s.walls) throw InvalidArgument("bonding: presettle needs walls (walls = false)");
    validate(s.installed);
}
}  // namespace detail

// The pairs to bond, sorted (i < j). `extra` (if given) counts the pairs added for min_bonds.
inline std::vector<IndexPair> bond_pairs(const Packing& p, const BondingSpec& s, std::size_t* extra = nullptr) {
    detail::validate(s);
    if (p.size() == 0) return {};
    const double rmax = *std::max_element(p.radius.begin(), p.radius.end());
    auto gap = [&](const IndexPair& q) {
        return (p.position[q.second] - p.position[q.first]).norm() - p.radius[q.first] - p.radius[q.second];
    };
    const auto near = pairs_within(p, rmax);  // reach for the nearest-neighbour bonds too
    std::vector<IndexPair> out;
    std::vector<int> z(p.size(), 0);
    std::vector<char> taken(near.size(), 0);
    for (std::size_t k = 0; k < near.size(); ++k)
        if (gap(near[k]) < s.gap_ratio * std::min(p.radius[near[k].first], p.radius[near[k].second])) {
            out.push_back(near[k]);
            taken[k] = 1;
            ++z[near[k].first], ++z[near[k].second];
        }
    // Particles short of min_bonds: their nearest untaken neighbours by gap, in index order.
    std::vector<std::vector<std::size_t>> of(p.size());
    for (std::size_t k = 0; k < near.size(); ++k) of[near[k].first].push_back(k), of[near[k].second].push_back(k);
    std::size_t added = 0;
    for (std::size_t i = 0; i < p.size() && s.rattlers == Rattlers::bond_to_neighbours; ++i) {
        if (z[i] >= s.min_bonds) continue;
        auto& c = of[i];
        std::stable_sort(c.begin(), c.end(), [&](std::size_t a, std::size_t b) { return gap(near[a]) < gap(near[b]); });
        for (std::size_t k : c) {
            if (z[i] >= s.min_bonds) break;
            if (taken[k]) continue;
            taken[k] = 1;
            out.push_back(near[k]);
            ++z[near[k].first], ++z[near[k].second];
            ++added;
        }
    }
    std::sort(out.begin(), out.end());
    if (extra) *extra = added;
    return out;
}

// The packing without the particles that have fewer than min_bonds bonds by the gap rule,
// removed repeatedly (a removal can leave a neighbour short). `dropped` counts them.
inline Packing drop_rattlers(const Packing& p, const BondingSpec& s, std::size_t* dropped = nullptr) {
    auto only_gap = s;
    only_gap.rattlers = Rattlers::drop;
    const auto pairs = bond_pairs(p, only_gap);
    std::vector<char> keep(p.size(), 1);
    for (bool changed = true; changed;) {
        std::vector<int> z(p.size(), 0);
        for (const auto& [i, j] : pairs)
            if (keep[i] && keep[j]) ++z[i], ++z[j];
        changed = false;
        for (std::size_t i = 0; i < p.size(); ++i)
            if (keep[i] && z[i] < s.min_bonds) keep[i] = 0, changed = true;
    }
    Packing q;
    q.width = p.width, q.height = p.height, q.seed = p.seed;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (!keep[i]) continue;
        q.position.push_back(p.position[i]);
        q.radius.push_back(p.radius[i]);
        q.phase.push_back(p.phase.empty() ? std::uint16_t{0} : p.phase[i]);
    }
    if (dropped) *dropped = p.size() - q.size();
    return q;
}

// Adds the packing's particles (density by phase) and, if wall_stiffness > 0, its four walls.
template <class M>
void add_packing(M& model, const Packing& p, const std::function<double(std::uint16_t)>& density,
                 double wall_stiffness) {
    for (std::size_t i = 0; i < p.size(); ++i) model.add_particle({p.position[i], p.radius[i], density(p.phase[i]), p.phase[i]});
    if (wall_stiffness == 0.0) return;
    model.add_wall(make_wall<2>("left", {0.0, 0.0}, {1.0, 0.0}, wall_stiffness));
    model.add_wall(make_wall<2>("right", {p.width, 0.0}, {-1.0, 0.0}, wall_stiffness));
    model.add_wall(make_wall<2>("bottom", {0.0, 0.0}, {0.0, 1.0}, wall_stiffness));
    model.add_wall(make_wall<2>("top", {0.0, p.height}, {0.0, -1.0}, wall_stiffness));
}

// The model's particles as a packing of the box W x H.
template <class M>
Packing packing_of(const M& model, double W, double H, std::uint64_t seed = 0) {
    Packing p;
    p.width = W, p.height = H, p.seed = seed;
    p.position = model.particles().position;
    p.radius = model.particles().radius;
    p.phase = model.particles().phase;
    return p;
}

// Cycles to `ratio` with the specimen's damping and step; throws IterationLimitError naming
// the limit if it takes more than `max_steps`. Returns the steps used.
template <class M>
long settle(M& model, const BondingSpec& s, double* ratio_out, const char* what) {
    model.integrator().damping = damping::Local(s.damping);
    model.set_threads(s.threads);
    model.use_critical_fraction(s.time_step_fraction);
    double ratio = 0.0;
    const long steps = cycle_until(model, s.relax_ratio, s.relax_max_steps, s.check_interval, &ratio);
    if (!(ratio < s.relax_ratio))
        throw IterationLimitError(fmt::format("bonding: {} not at rest after relax_max_steps = {} cycles "
                                              "(unbalanced-force ratio {:.3g}, criterion {:.3g})",
                                              what, s.relax_max_steps, ratio, s.relax_ratio));
    if (ratio_out) *ratio_out = ratio;
    return steps;
}

// Presettles an unbonded specimen between its walls, then installs sigma_0 (s.installed)
// with the same cycling: the one path for calibration samples, matrix specimens and RVEs.
template <class M>
long presettle_and_install(M& model, double W, double H, const BondingSpec& s, StressInstallReport& installed,
                           const char* what) {
    long steps = settle(model, s, nullptr, what);
    installed = install_stress(
        model, W, H, s.installed,
        [&](double m) {
            detail::scale_radii(model, m);
            model.rebuild();
            model.use_critical_fraction(s.time_step_fraction);
        },
        [&] { return settle(model, s, nullptr, what); });
    return steps + installed.steps;
}

// The walls' stiffness a specimen of `matrix` gets from `s`: 0 when it has no walls.
inline double wall_stiffness(const BondingSpec& s, const BondedMaterial& matrix) {
    if (!s.walls) return 0.0;
    return s.wall_stiffness > 0 ? s.wall_stiffness : matrix.particle_kn();
}

inline std::size_t count_unbonded(std::size_t n, const std::vector<IndexPair>& pairs) {
    std::vector<char> has(n, 0);
    for (const auto& [i, j] : pairs) has[i] = has[j] = 1;
    return static_cast<std::size_t>(std::count(has.begin(), has.end(), 0));
}

// Bonds a presettled specimen: bond_pairs on its current positions, each made by
// `make_bond(i, j)`; then, without walls, removes them and relaxes. Fills `r`.
template <class M, class MakeBond>
void bond_settled(M& model, double W, double H, const BondingSpec& s, MakeBond&& make_bond, BondingReport& r) {
    const auto pairs = bond_pairs(packing_of(model, W, H), s, &r.extra_bonds);
    for (const auto& [i, j] : pairs) make_bond(i, j);
    r.bonds = pairs.size();
    r.unbonded = count_unbonded(model.size(), pairs);
    if (!s.keep_walls)
        while (!model.walls().empty()) model.remove_wall(model.walls().size() - 1);
    r.relax_steps = settle(model, s, &r.unbalanced_force_ratio, "bonded specimen");
}

// A bonded matrix specimen from a packing: every pair of bond_pairs gets a matrix parallel bond.
inline MatrixModel make_matrix_specimen(const Packing& p, const MatrixMaterial& mat = {}, const BondingSpec& s = {},
                                        BondingReport* report = nullptr) {
    detail::validate(s);
    require_positive("matrix density", mat.density);
    MatrixModel model{law::LinearContact(mat.contact()), law::ParallelBond(mat.bond())};
    BondingReport r;
    add_packing(model, p, [&](std::uint16_t) { return mat.density; }, wall_stiffness(s, mat));
    if (s.presettle) r.presettle_steps = presettle_and_install(model, p.width, p.height, s, r.installed, "unbonded specimen");
    bond_settled(model, p.width, p.height, s, [&](std::uint32_t i, std::uint32_t j) { model.bond<law::ParallelBond>(i, j); }, r);
    if (report) *report = r;
    return model;
}

// The packing presettled unbonded in `mat` between its walls with sigma_0 installed (s.installed),
// for specimens bonded later without walls (calibration samples). Fills `report` if given.
inline Packing installed_packing(const Packing& p, const BondedMaterial& mat, BondingSpec s,
                                 StressInstallReport* report = nullptr) {
    s.walls = s.presettle = true;
    detail::validate(s);
    MatrixModel model{law::LinearContact(mat.contact()), law::ParallelBond(mat.bond())};
    add_packing(model, p, [&](std::uint16_t) { return mat.density; }, wall_stiffness(s, mat));
    StressInstallReport r;
    presettle_and_install(model, p.width, p.height, s, r, "unbonded packing");
    if (report) *report = r;
    Packing q = packing_of(model, p.width, p.height, p.seed);
    q.wall_stress = r.after;
    return q;
}

}  // namespace crackle::specimen
