#pragma once
// Random fibre cross-sections (circles) in a square RVE of side L, at a target fibre volume
// fraction, for the paper's section 4.1 (E-glass/MY750, V_f 0.60, d ~ N(6.6, 0.3106) um).
//
// Method: "grow and relax" (soft-disc relaxation, cf. Lubachevsky-Stillinger growth and the
// random sequence expansion of Yang et al. 2013). Random sequential adsorption jams near
// V_f 0.55; relaxing overlapping discs does not.
//  1. Diameters: truncated normal (+-3 s.d., Box-Muller on our own uniform draws: the same
//     layout from a seed with any standard library; only libm's last-bit rounding of log/cos
//     could differ between platforms). Draw until the summed area passes
//     V_f L^2, keep whichever of N-1 or N fibres is nearer the target, then scale all
//     diameters by one common factor (reported as diameter_scale, within +-0.4 % at L = 63 um)
//     so the achieved V_f equals the target to rounding.
//  2. Each fibre excludes a disc of radius rho = r + min_gap/2, so disjoint discs keep the gap.
//     Centres start uniformly at random with the discs shrunk by lambda (excluded-area fraction
//     0.2), overlaps allowed.
//  3. Sweeps: for every overlapping pair (cell list, minimum image when periodic) move both
//     centres apart along their line by half the overlap (Gauss-Seidel), clamp to the walls
//     when wall-bounded; grow lambda by 0.5 % after a sweep whose largest overlap is small.
//     Stop after a sweep at lambda = 1 that moved nothing: that sweep was an exact check.
//     If lambda stalls for 200 sweeps (a locked cluster, mostly against walls), shrink it 2 %
//     and kick every centre a little ("shake"), then carry on.
//  4. Stirring (cf. Melro et al. 2008): stir_sweeps sweeps of hard-disc Metropolis moves, each
//     accepted only if all gaps hold. Relaxation leaves ~96 % of fibres exactly min_gap from a
//     neighbour; stirring spreads the gaps towards the equilibrium (unbiased) distribution.
// No direction or position is preferred, so the layout is statistically isotropic (and
// homogeneous when periodic; walls cause the usual layering next to them).
// Periodic: a fibre cut by an edge is stored once, at its centre inside [0, L)^2, and wraps.
#include "crackle/core/error.hpp"
#include "crackle/specimen/fibre_geometry.hpp"
#include "crackle/core/vector.hpp"
#include "crackle/io/file.hpp"
#include "crackle/materials/paper.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace crackle::specimen {

namespace detail {

// Square cells at least min_cell wide, so all partners within min_cell lie in the 3 x 3 block
// around a point; fewer than 3 cells a side collapse to one, so no cell is visited twice.
struct CellGrid {
    bool periodic = true;
    int nc = 1;
    double cell = 0.0;
    std::vector<std::vector<int>> members;

    int coord(double v) const { return std::clamp(static_cast<int>(v / cell), 0, nc - 1); }
    int index(const Vec<2>& p) const { return coord(p.x()) + nc * coord(p.y()); }
    void build(const std::vector<Vec<2>>& x, double box, bool periodic_, double min_cell) {
        periodic = periodic_;
        nc = static_cast<int>(box / min_cell);
        if (nc < 3) nc = 1;
        cell = box / nc;
        members.resize(static_cast<std::size_t>(nc) * nc);
        for (auto& m : members) m.clear();
        for (int i = 0; i < static_cast<int>(x.size()); ++i) members[index(x[i])].push_back(i);
    }
    void move(int i, const Vec<2>& from, const Vec<2>& to) {
        const int a = index(from), b = index(to);
        if (a == b) return;
        members[a].erase(std::find(members[a].begin(), members[a].end(), i));
        members[b].push_back(i);
    }
    template <class F>
    void for_near(const Vec<2>& p, F&& f) const {
        if (nc == 1) return (void)std::for_each(members[0].begin(), members[0].end(), f);
        const int cx = coord(p.x()), cy = coord(p.y());
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                int qx = cx + dx, qy = cy + dy;
                if (periodic) { qx = (qx + nc) % nc; qy = (qy + nc) % nc; }
                else if (qx < 0 || qy < 0 || qx >= nc || qy >= nc) continue;
                for (int j : members[qx + nc * qy]) f(j);
            }
    }
};

inline void validate(const FibreLayoutSpec& s) {
    require_positive("box", s.box);
    require_positive("volume_fraction", s.volume_fraction);
    require_in_range("volume_fraction", s.volume_fraction, 0.0, max_fibre_volume_fraction);
    require_positive("mean_diameter", s.mean_diameter);
    require_non_negative("diameter_sd", s.diameter_sd);
    if (3.0 * s.diameter_sd >= s.mean_diameter)
        throw_invalid("diameter_sd", s.diameter_sd, "must be below mean_diameter / 3 (draws are cut at +-3 s.d.)");
    require_non_negative("min_gap", s.min_gap);
    require_non_negative("wall_gap", s.wall_gap);
    if (s.max_iterations < 1) throw_invalid("max_iterations", s.max_iterations, "must be >= 1");
    if (s.stir_sweeps < 0) throw_invalid("stir_sweeps", s.stir_sweeps, "must be >= 0");
    const double d_max = s.mean_diameter + 3.0 * s.diameter_sd;
    if (s.periodic && 2.0 * (d_max + s.min_gap) > s.box)
        throw InvalidArgument(fmt::format(
            "invalid box = {}: a periodic box must be at least 2 x (largest diameter {} + min_gap {}) = {}",
            s.box, d_max, s.min_gap, 2.0 * (d_max + s.min_gap)));
    if (!s.periodic && d_max + 2.0 * s.wall_gap > s.box)
        throw InvalidArgument(fmt::format(
            "invalid box = {}: smaller than the largest diameter {} + 2 x wall_gap {}", s.box, d_max, s.wall_gap));
    const double target_area = s.volume_fraction * s.box * s.box;
    const double mean_area = std::numbers::pi * 0.25 * s.mean_diameter * s.mean_diameter;
    if (target_area < 0.5 * mean_area)
        throw InvalidArgument(fmt::format(
            "invalid volume_fraction = {}: box {} holds less than half a mean fibre at that fraction",
            s.volume_fraction, s.box));
    const double inflate = (s.mean_diameter + s.min_gap) / s.mean_diameter;
    const double excluded = s.volume_fraction * inflate * inflate;
    if (excluded > max_excluded_area_fraction)
        throw InvalidArgument(fmt::format(
            "invalid min_gap = {} with volume_fraction = {}: fibres grown by half the gap would cover "
            "{:.3f} of the box, above the reachable {}",
            s.min_gap, s.volume_fraction, excluded, max_excluded_area_fraction));
}

// Step 1 of the header comment: radii and the common diameter scale.
inline std::vector<double> draw_radii(const FibreLayoutSpec& s, std::mt19937_64& rng, double& scale) {
    const double target = s.volume_fraction * s.box * s.box;
    const double d_min = s.mean_diameter - 3.0 * s.diameter_sd;
    const double max_fibres = std::min(1e8, 10.0 + target / (std::numbers::pi * 0.25 * d_min * d_min));
    std::vector<double> d;
    double area = 0.0;
    while (area < target) {
        if (static_cast<double>(d.size()) >= max_fibres)
            throw IterationLimitError(fmt::format("draw_radii: more than {:.0f} fibres drawn", max_fibres));
        d.push_back(truncated_normal(rng, s.mean_diameter, s.diameter_sd));
        area += std::numbers::pi * 0.25 * d.back() * d.back();
    }
    const double last = std::numbers::pi * 0.25 * d.back() * d.back();
    if (d.size() > 1 && target - (area - last) < area - target) {
        d.pop_back();
        area -= last;
    }
    scale = std::sqrt(target / area);
    std::vector<double> r(d.size());
    for (std::size_t i = 0; i < d.size(); ++i) r[i] = 0.5 * scale * d[i];
    return r;
}

}  // namespace detail

namespace detail {
// The placement of generate_fibre_layout: discs of the drawn radii grown from a fraction of
// their size by Gauss-Seidel relaxation of overlaps (excluded radii: radius + min_gap / 2),
// then stirred by Monte Carlo moves that keep every gap.
class FibrePlacer {
public:
    FibrePlacer(const FibreLayoutSpec& s, std::vector<double> radius, std::mt19937_64& rng)
        : s_(s), radius_(std::move(radius)), n_(static_cast<int>(radius_.size())), L_(s.box), per_(s.periodic),
          rng_(rng), rho_(n_), x_(n_) {
        double excluded = 0.0;
        for (int i = 0; i < n_; ++i) {
            rho_[i] = radius_[i] + 0.5 * s_.min_gap;
            rho_max_ = std::max(rho_max_, rho_[i]);
            rho_mean_ += rho_[i] / n_;
            excluded += std::numbers::pi * rho_[i] * rho_[i] / (L_ * L_);
        }
        const double max_r = rho_max_ - 0.5 * s_.min_gap;
        if ((per_ && 4.0 * rho_max_ > L_) || (!per_ && 2.0 * (max_r + s_.wall_gap) > L_))
            throw InvalidArgument(fmt::format("invalid box = {}: too small for the largest fibre (radius {} after "
                                              "scaling to the volume fraction)", L_, max_r));
        lambda_ = std::min(1.0, std::sqrt(start_fraction / excluded));
        for (int i = 0; i < n_; ++i)
            for (int k = 0; k < 2; ++k) {
                const double u = uniform01(rng_);
                x_[i][k] = per_ ? u * L_ : wall_lo(i) + u * (L_ - 2.0 * wall_lo(i));
            }
    }

    // Grows lambda to 1 until a sweep moves nothing; returns the sweeps it took.
    int grow() {
        CellGrid grid;
        int since_change = 0;  // sweeps since lambda last changed
        for (int sweep = 1;; ++sweep) {
            if (sweep > s_.max_iterations) throw stuck();
            bool moved = false;
            for (int i = 0; i < n_; ++i) moved |= place(x_[i], i);
            max_overlap_ = 0.0, pushes_ = 0;
            grid.build(x_, L_, per_, 2.0 * lambda_ * rho_max_);
            for (int i = 0; i < n_; ++i)  // i's cell may be stale after a push: see the stop test
                grid.for_near(x_[i], [&](int j) { if (j > i) relax(i, j); });
            // A sweep that moved nothing used exact cells, so its "no overlap" is a proof.
            if (!moved && pushes_ == 0 && lambda_ == 1.0) return sweep;
            const double before = lambda_;
            if (max_overlap_ < calm_overlap * lambda_ * rho_mean_) lambda_ = std::min(1.0, lambda_ * (1.0 + growth));
            since_change = (lambda_ != before) ? 0 : since_change + 1;
            if (since_change > stall_sweeps) {  // Gauss-Seidel can lock a frustrated cluster (walls, corners)
                shake();
                since_change = 0;
            }
        }
    }

    // Step 4, stirring: returns the acceptance. The test is the same exact check as the relaxation's.
    double stir() {
        double step = 0.1 * rho_mean_;
        long accepted = 0;
        CellGrid grid;
        grid.build(x_, L_, per_, 2.0 * rho_max_);
        for (int sweep = 0; sweep < s_.stir_sweeps; ++sweep) {
            long acc_here = 0;
            for (int i = 0; i < n_; ++i) {
                Vec<2> trial = x_[i];
                for (int k = 0; k < 2; ++k) trial[k] += step * (2.0 * uniform01(rng_) - 1.0);
                if (place(trial, i)) continue;  // beyond a wall: reject
                bool ok = true;
                grid.for_near(trial, [&](int j) { ok = ok && (j == i || !too_close(i, j, trial)); });
                if (!ok) continue;
                grid.move(i, x_[i], trial);
                x_[i] = trial;
                ++acc_here;
            }
            accepted += acc_here;
            // Aim for about 40 % acceptance; steps beyond a mean radius gain nothing.
            const double rate = static_cast<double>(acc_here) / n_;
            step = std::min(rho_mean_, step * (rate > 0.4 ? 1.1 : 0.9));
        }
        return s_.stir_sweeps > 0 ? static_cast<double>(accepted) / (double(n_) * s_.stir_sweeps) : 0.0;
    }

    std::vector<Fibre> fibres() const {
        std::vector<Fibre> f(n_);
        for (int i = 0; i < n_; ++i) f[i] = Fibre{x_[i], radius_[i]};
        return f;
    }

private:
    // Growth schedule: tuned on the 63 um box; cheap to make gentler, costly to make greedy.
    static constexpr double start_fraction = 0.2;   // excluded-area fraction at the first sweep
    static constexpr double growth = 0.005;         // lambda *= 1 + growth after a calm sweep
    static constexpr double calm_overlap = 0.02;    // "calm": largest overlap < this x mean rho
    static constexpr double push_margin = 1e-4;     // separate a little past contact: finite convergence
    static constexpr int stall_sweeps = 200;        // sweeps without growth or success before a shake
    static constexpr double shake_shrink = 0.98;    // a shake shrinks lambda by this and kicks all centres
    static constexpr double shake_kick = 0.1;       // by up to this x mean rho, to unjam a locked cluster

    double wall_lo(int i) const { return lambda_ * (radius_[i] + s_.wall_gap); }

    bool place(Vec<2>& p, int i) const {  // wrap or clamp p for fibre i; true if clamped
        bool clamped = false;
        for (int k = 0; k < 2; ++k) {
            if (per_) { p[k] = wrap(p[k], L_); continue; }
            const double c = std::clamp(p[k], wall_lo(i), L_ - wall_lo(i));
            clamped |= (c != p[k]);
            p[k] = c;
        }
        return clamped;
    }

    bool too_close(int i, int j, const Vec<2>& xi) const {
        const double contact = lambda_ * (rho_[i] + rho_[j]);
        return separation(xi, x_[j], L_, per_).squaredNorm() < contact * contact;
    }

    void relax(int i, int j) {
        const Vec<2> d = separation(x_[i], x_[j], L_, per_);
        const double contact = lambda_ * (rho_[i] + rho_[j]);
        if (d.squaredNorm() >= contact * contact) return;
        const double dist = d.norm();
        Vec<2> e;
        if (dist > 0.0) e = d / dist;
        else {  // coincident centres: any direction will do, drawn so the seed fixes it
            const double a = 2.0 * std::numbers::pi * uniform01(rng_);
            e = Vec<2>(std::cos(a), std::sin(a));
        }
        const double push = 0.5 * (contact * (1.0 + push_margin) - dist);
        x_[i] -= push * e;
        x_[j] += push * e;
        place(x_[i], i);
        place(x_[j], j);
        max_overlap_ = std::max(max_overlap_, contact - dist);
        ++pushes_;
    }

    void shake() {
        lambda_ *= shake_shrink;
        for (int i = 0; i < n_; ++i) {
            const double a = 2.0 * std::numbers::pi * uniform01(rng_);
            const double m = shake_kick * rho_mean_ * lambda_ * uniform01(rng_);
            x_[i] += m * Vec<2>(std::cos(a), std::sin(a));
        }
    }

    IterationLimitError stuck() const {
        return IterationLimitError(fmt::format(
            "generate_fibre_layout: no gap-respecting layout after max_iterations = {} sweeps "
            "({} fibres, volume_fraction {}, min_gap {}, box {}, {}); reached {:.4f} of full size with "
            "largest overlap {:.3g} m; raise max_iterations, lower volume_fraction / min_gap, or try "
            "another seed (wall-bounded boxes a few fibres wide are the hardest)",
            s_.max_iterations, n_, s_.volume_fraction, s_.min_gap, L_, per_ ? "periodic" : "walls", lambda_,
            max_overlap_));
    }

    const FibreLayoutSpec& s_;
    std::vector<double> radius_;
    int n_;
    double L_;
    bool per_;
    std::mt19937_64& rng_;
    std::vector<double> rho_;  // excluded-disc radii
    double rho_max_ = 0.0, rho_mean_ = 0.0, lambda_ = 0.0, max_overlap_ = 0.0;
    long pushes_ = 0;
    std::vector<Vec<2>> x_;
};
}  // namespace detail

inline FibreLayout generate_fibre_layout(const FibreLayoutSpec& s) {
    detail::validate(s);
    std::mt19937_64 rng(s.seed);
    FibreLayout out;
    out.box = s.box;
    out.periodic = s.periodic;
    detail::FibrePlacer placer(s, detail::draw_radii(s, rng, out.diameter_scale), rng);
    out.iterations = placer.grow();
    out.stir_acceptance = placer.stir();
    out.fibres = placer.fibres();
    out.min_gap_found = min_surface_gap(out);
    return out;
}

}  // namespace crackle::specimen
