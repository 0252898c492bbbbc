// Dynamics of the step: conservation of momentum and energy, the critical time step
// (paper Eq 27), instability, local damping and density scaling, against hand calculation.
#include "test_support.hpp"

#include <doctest/doctest.h>

#include <numbers>
#include <random>

using namespace crackle;
using crackle::test::rel_diff;

namespace {

constexpr double r0 = 1.0e-3, rho = 2500.0, kn_bar = 1.0e12;

law::BondMaterial material(double ratio = 2.0) {
    law::BondMaterial b;
    b.normal_stiffness_per_area = kn_bar;
    b.stiffness_ratio = ratio;
    return b;
}

// A bonded hexagonal lattice nx x ny of discs r0, every touching pair bonded.
template <class M>
void build_lattice(M& m, int nx, int ny) {
    const auto lat = specimen::make_hex_lattice({nx, ny, r0, rho, 0});
    for (const auto& x : lat.positions) m.add_particle({x, r0, rho, 0});
    for (const auto& [i, j] : lat.neighbours) m.template bond<law::ParallelBond>(i, j);
}

// Random velocities (uniform in [-a, a] per component, plus `mean`) and spins.
template <class M>
void stir(M& m, std::uint64_t seed, double a, Vec<2> mean, double spin) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto& p = m.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
        p.velocity[i] = mean + a * Vec<2>{u(g), u(g)};
        p.spin[i] = spin * u(g);
    }
}

template <class M>
Vec<2> momentum(const M& m) {
    const auto& p = m.particles();
    Vec<2> s = Vec<2>::Zero();
    for (std::size_t i = 0; i < p.size(); ++i) s += p.mass[i] * p.velocity[i];
    return s;
}

// Angular momentum about the centre of mass: sum (x - xc) x m v + I w; and a scale for it.
template <class M>
std::pair<double, double> angular_momentum(const M& m) {
    const auto& p = m.particles();
    Vec<2> xc = Vec<2>::Zero();
    double mt = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        xc += p.mass[i] * p.position[i];
        mt += p.mass[i];
    }
    xc /= mt;
    double l = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec<2> r = p.position[i] - xc;
        l += p.mass[i] * moment_of(r, p.velocity[i]) + p.inertia[i] * p.spin[i];
        scale += p.mass[i] * r.norm() * p.velocity[i].norm() + p.inertia[i] * std::abs(p.spin[i]);
    }
    return {l, scale};
}

}  // namespace

TEST_CASE("dynamics: a free bonded cluster conserves linear and angular momentum") {
    test::BondModel<> m{law::ParallelBond(material())};
    build_lattice(m, 6, 5);
    stir(m, 12345, 0.5, {1.0, -0.5}, 500.0);
    m.use_critical_fraction(0.5);
    const Vec<2> p0 = momentum(m);
    const auto [l0, lscale] = angular_momentum(m);
    double scale = 0.0;
    for (std::size_t i = 0; i < m.size(); ++i) scale += m.particles().mass[i] * m.particles().velocity[i].norm();
    double worst_p = 0.0, worst_l = 0.0;
    for (int block = 0; block < 20; ++block) {
        m.run(1000);
        worst_p = std::max(worst_p, (momentum(m) - p0).norm() / scale);
        worst_l = std::max(worst_l, std::abs(angular_momentum(m).first - l0) / lscale);
    }
    MESSAGE("momentum drift over 2e4 steps: linear " << worst_p << ", angular " << worst_l << " (relative)");
    // Pair forces are equal and opposite, so sum m v changes only by rounding: 1e-12 of
    // sum m |v|.
    CHECK(worst_p < 1e-12);
    // Leapfrog conserves sum x(n+1) x m v(n+1/2) + I w(n+1/2) exactly for forces that act
    // at the contact point with equal and opposite couples (the torques of a pair sum to
    // zero about any point), so what is left is rounding too: 1e-11 of the scale
    // sum |x - xc| m |v| + I |w| (positions ~1e-2 m carry ~1e-18 m rounding per step).
    CHECK(worst_l < 1e-11);
    // And the cluster did move and deform: the bonds carry force.
    CHECK(measure::strain_energy(m) > 0.0);
}

TEST_CASE("dynamics: an undamped bonded lattice conserves energy over 1e5 steps at 0.5 critical") {
    test::BondModel<> m{law::ParallelBond(material())};
    build_lattice(m, 8, 8);
    stir(m, 777, 0.2, Vec<2>::Zero(), 200.0);
    const auto rep = m.use_critical_fraction(0.5);
    CHECK(rel_diff(rep.dt, 0.5 * rep.critical) < 1e-15);
    auto& p = m.particles();
    const std::size_t n = m.size();
    // Energy at full step n: strain energy of the state computed at x(n), kinetic energy of
    // the full-step velocities v(n) = (v(n-1/2) + v(n+1/2)) / 2 (and likewise spin).
    std::vector<Vec<2>> v_before(n);
    std::vector<double> w_before(n);
    auto energy_of_step = [&] {
        for (std::size_t i = 0; i < n; ++i) {
            v_before[i] = p.velocity[i];
            w_before[i] = p.spin[i];
        }
        m.step();
        double ke = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const Vec<2> v = 0.5 * (v_before[i] + p.velocity[i]);
            const double w = 0.5 * (w_before[i] + p.spin[i]);
            ke += 0.5 * p.mass[i] * v.squaredNorm() + 0.5 * p.inertia[i] * w * w;
        }
        return ke + measure::strain_energy(m);
    };
    const int steps = 100000, every = 10;
    std::vector<double> e;
    e.reserve(steps / every);
    for (int s = 0; s < steps; ++s) {
        if (s % every == 0) e.push_back(energy_of_step());
        else m.step();
    }
    // Linear fit of E against sample index; drift = slope x run length / mean.
    const double N = static_cast<double>(e.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0, lo = e[0], hi = e[0];
    for (std::size_t k = 0; k < e.size(); ++k) {
        const double x = static_cast<double>(k);
        sx += x;
        sy += e[k];
        sxx += x * x;
        sxy += x * e[k];
        lo = std::min(lo, e[k]);
        hi = std::max(hi, e[k]);
    }
    const double mean = sy / N;
    const double slope = (N * sxy - sx * sy) / (N * sxx - sx * sx);
    const double drift = slope * N / mean;
    const std::size_t w = e.size() / 10;
    double first = 0, last = 0;
    for (std::size_t k = 0; k < w; ++k) {
        first += e[k];
        last += e[e.size() - 1 - k];
    }
    const double window_drift = (last - first) / first;
    const double spread = (hi - lo) / mean;
    MESSAGE("energy over 1e5 steps at 0.5 critical: fit drift " << drift << ", first-vs-last 10% window "
                                                                  << window_drift << ", spread (max-min)/mean " << spread);
    // Bounds: drift below 1e-3 relative either way; the O(dt^2) wobble at 0.5 critical below
    // 5 %. Measured: drift +1.5e-4, wobble 1.8 %. The drift is not zero: the incremental shear
    // update (Eq 6, increments v(n-1/2).t(n) dt) is not symplectic, and the energy it adds grows
    // ~t^2 and ~dt^2 (2.3 % after 1e6 steps at 0.5 critical, 0.56 % at 0.25, 0.13 % at 0.125);
    // with the shear spring switched off it stays below 1e-5 over 1e6 steps.
    CHECK(std::abs(drift) < 1e-3);
    CHECK(std::abs(window_drift) < 1e-3);
    CHECK(spread < 0.05);
}

TEST_CASE("dynamics: critical time step of two bonded discs by hand (Eq 27)") {
    // Equal discs r = 1e-3 m: m = 2500 pi 1e-6 = 7.854e-3 kg, I = m r^2 / 2 = 3.927e-9 kg m^2.
    // Bond: A = 2e-3 m^2, I_b = 2/3 1e-9 m^4, kn = 1e12 Pa/m, ks = kn / ratio.
    // Each disc: k_tran = kn A + ks A; k_rot = ks A r^2 + kn I_b.
    const double mass = rho * std::numbers::pi * r0 * r0, inertia = 0.5 * mass * r0 * r0;
    const double A = 2.0 * r0, Ib = 2.0 / 3.0 * r0 * r0 * r0;
    for (const double ratio : {1.0, 10.0}) {
        CAPTURE(ratio);
        test::BondModel<> m{law::ParallelBond(material(ratio))};
        m.add_particle({{0.0, 0.0}, r0, rho, 0});
        m.add_particle({{2.0 * r0, 0.0}, r0, rho, 0});
        m.bond<law::ParallelBond>(0, 1);
        const double ks_bar = kn_bar / ratio;
        const double kt = kn_bar * A + ks_bar * A, kr = ks_bar * A * r0 * r0 + kn_bar * Ib;
        const double t_tran = std::sqrt(mass / kt), t_rot = std::sqrt(inertia / kr);
        const auto c = m.critical_time_step();
        CHECK(rel_diff(c.dt, std::min(t_tran, t_rot)) < 1e-14);
        CHECK(c.limiting_particle == 0);
        // ratio 1: k_tran = 4e9 N/m -> 1.4012e-6 s; k_rot = 2000 + 666.7 N m -> 1.2135e-6 s (rotation limits).
        // ratio 10: k_tran = 2.2e9 -> 1.8894e-6 s; k_rot = 200 + 666.7 -> 2.1286e-6 s (translation limits).
        if (ratio == 1.0) CHECK(rel_diff(c.dt, 1.2135e-6) < 1e-4);
        else CHECK(rel_diff(c.dt, 1.8894e-6) < 1e-4);
        // A held disc still counts its own stiffness; fixity does not change the estimate.
        m.particles().fixity[0] = fix_all;
        CHECK(rel_diff(m.critical_time_step().dt, c.dt) < 1e-15);
    }
}

TEST_CASE("dynamics: dt above the stable limit is refused; instability is reported") {
    test::BondModel<> m{law::ParallelBond(material())};
    m.add_particle({{0.0, 0.0}, r0, rho, 0});
    m.add_particle({{2.0 * r0, 0.0}, r0, rho, 0});
    m.bond<law::ParallelBond>(0, 1);
    const double crit = m.critical_time_step().dt;
    // 2.5 x critical without density scaling: refused, naming the time step.
    CHECK_THROWS_WITH_AS(m.set_time_step(2.5 * crit), doctest::Contains("time step"), InvalidArgument);
    CHECK_THROWS_WITH_AS(m.set_time_step(2.5 * crit), doctest::Contains("critical"), InvalidArgument);
    // The default safety factor is 0.8: 0.9 x critical is refused too, 1.0 x with safety 1 is not.
    CHECK_THROWS_AS(m.set_time_step(0.9 * crit), InvalidArgument);
    CHECK_NOTHROW(m.set_time_step(crit, {1.0, false}));
    CHECK(m.dt() == crit);
    // At exactly Eq 27's step the pair is stable (the leapfrog limit for this pair is
    // 2 / omega_max, above sqrt(m / k)): a stretched bond just oscillates.
    auto& p = m.particles();
    p.position[1].x() += 1.0e-7;
    CHECK_NOTHROW(m.run(5000));
    CHECK(std::abs(p.position[1].x() - p.position[0].x() - 2.0 * r0) < 1.0e-6);

    // A particle thrown at two radii per step: InstabilityError names step, particle, quantity.
    p.velocity[1] = {2.0 * r0 / m.dt(), 0.0};
    bool thrown = false;
    try {
        m.step();
    } catch (const InstabilityError& e) {
        thrown = true;
        CHECK(e.step() == 5000);
        CHECK(e.particle() == 1);
        CHECK(e.quantity() == "displacement per step / radius");
        CHECK(std::string(e.what()).find("step 5000") != std::string::npos);
        CHECK(std::string(e.what()).find("particle 1") != std::string::npos);
    }
    CHECK(thrown);
}

TEST_CASE("dynamics: a run made unstable behind the check's back is caught") {
    // dt = 0.8 x critical, then the bond is made 100 x stiffer by hand (the check does not
    // see it): dt is now 8 x critical and the pair's oscillation grows exponentially.
    test::BondModel<> m{law::ParallelBond(material())};
    m.add_particle({{0.0, 0.0}, r0, rho, 0});
    m.add_particle({{2.0 * r0, 0.0}, r0, rho, 0});
    m.bond<law::ParallelBond>(0, 1);
    m.set_time_step(0.8 * m.critical_time_step().dt);
    auto& prm = m.pair_set<law::ParallelBond>().params[0];
    prm.kn_area *= 100.0;
    prm.ks_area *= 100.0;
    prm.kn_inertia *= 100.0;
    m.particles().velocity[1] = {1.0e-3, 1.0e-3};
    std::int64_t at = -1;
    std::string quantity;
    try {
        m.run(1000);
    } catch (const InstabilityError& e) {
        at = e.step();
        quantity = e.quantity();
        CHECK((e.particle() == 0 || e.particle() == 1));
    }
    // Growth per step ~ (omega dt)^2 ~ 100: caught within a few dozen steps, long before NaN.
    CHECK(at > 0);
    CHECK(at < 100);
    CHECK_FALSE(quantity.empty());
    MESSAGE("instability caught at step " << at << " on '" << quantity << "'");
}

TEST_CASE("dynamics: local damping, amplitude ratio per half cycle = sqrt((1 - a) / (1 + a))") {
    // Disc j bonded to a held disc i, released from a stretch: one degree of freedom with
    // k = kn A. Local damping turns the force F into F - a |F| sign(v):
    //  - from an extreme to equilibrium F and v agree: the spring acts as (1 - a) k, so the
    //    kinetic energy at equilibrium is 1/2 (1 - a) k A0^2;
    //  - from equilibrium to the next extreme they oppose: (1 + a) k, so 1/2 (1 + a) k A1^2.
    // Hence A1 / A0 = sqrt((1 - a) / (1 + a)) per half cycle (README section 4 is right),
    // and (1 - a) / (1 + a) per full cycle: 0.7338 per half cycle for a = 0.3, 0.4201 for 0.7.
    for (const double alpha : {0.3, 0.7}) {
        CAPTURE(alpha);
        test::BondModel<damping::Local> m{law::ParallelBond(material())};
        m.integrator().damping = damping::Local(alpha);
        m.add_particle({{0.0, 0.0}, r0, rho, 0});
        m.add_particle({{2.0 * r0, 0.0}, r0, rho, 0});
        m.bond<law::ParallelBond>(0, 1);
        m.particles().fixity[0] = fix_all;
        auto& p = m.particles();
        // omega = sqrt(kn A / m) = sqrt(2e9 / 7.854e-3) = 5.046e5 rad/s; 2000 steps a period.
        const double omega = std::sqrt(2.0e9 / p.mass[1]);
        m.set_time_step(2.0 * std::numbers::pi / omega / 2000.0);
        const double a0 = 1.0e-6;
        p.position[1].x() += a0;
        // Largest |u| between velocity reversals; the first is the release stretch a0 itself.
        std::vector<double> extremes;
        double vprev = 0.0, peak = a0;
        for (int s = 0; s < 5 * 2000 && extremes.size() < 7; ++s) {
            m.step();
            const double u = p.position[1].x() - 2.0 * r0;
            const double v = p.velocity[1].x();
            if (std::abs(u) > std::abs(peak)) peak = u;
            if (s > 0 && v * vprev < 0.0) {  // velocity changed sign: an extreme
                extremes.push_back(peak);
                peak = 0.0;
            }
            vprev = v;
        }
        REQUIRE(extremes.size() == 7);
        const double expected = std::sqrt((1.0 - alpha) / (1.0 + alpha));
        for (std::size_t k = 1; k < extremes.size(); ++k) {
            CAPTURE(k);
            CHECK(extremes[k] * extremes[k - 1] < 0.0);  // alternate sides
            const double ratio = std::abs(extremes[k] / extremes[k - 1]);
            // 2000 steps a period: the switch of the damping sign lags by up to a step
            // (omega dt = 3.1e-3) and the extreme is sampled on the step grid: 1e-3
            // (measured: 1e-5).
            CHECK(rel_diff(ratio, expected) < 1e-3);
            // ... and clearly not (1 - a) / (1 + a), the per-full-cycle ratio.
            CHECK(rel_diff(ratio, (1.0 - alpha) / (1.0 + alpha)) > 0.2);
        }
        const double full = std::abs(extremes[2] / extremes[0]);
        MESSAGE("local damping alpha " << alpha << ": half-cycle ratio " << std::abs(extremes[1] / extremes[0])
                                       << " (sqrt((1-a)/(1+a)) = " << expected << "), full cycle " << full
                                       << " ((1-a)/(1+a) = " << (1.0 - alpha) / (1.0 + alpha) << ")");
        CHECK(rel_diff(full, (1.0 - alpha) / (1.0 + alpha)) < 2e-3);
    }
}

TEST_CASE("dynamics: density scaling lets dt exceed the critical step and the run is stable") {
    test::BondModel<> m{law::ParallelBond(material())};
    m.add_particle({{0.0, 0.0}, r0, rho, 0});
    m.add_particle({{2.0 * r0, 0.0}, r0, rho, 0});
    m.bond<law::ParallelBond>(0, 1);
    auto& p = m.particles();
    const double m0 = p.mass[0], i0 = p.inertia[0];
    const double crit = m.critical_time_step().dt;
    const double dt = 5.0 * crit;
    // Without scaling the relative normal mode (omega^2 = 2 kn A / m) would be far beyond
    // the leapfrog limit omega dt < 2: omega dt = sqrt(4e9 / 7.854e-3) x 5 x 1.535e-6 = 5.5.
    CHECK(std::sqrt(2.0 * 2.0e9 / m0) * dt > 2.0);
    const auto rep = m.set_time_step(dt, {0.8, true});
    // Each disc's step must grow from crit to dt / 0.8: mass x (5 / 0.8)^2 = 39.0625.
    const double f = (5.0 / 0.8) * (5.0 / 0.8);
    CHECK(rep.density_scaled);
    CHECK(rep.scaled_particles == 2);
    CHECK(rel_diff(rep.max_mass_factor, f) < 1e-12);
    CHECK(rel_diff(rep.mean_mass_factor, f) < 1e-12);
    CHECK(rel_diff(rep.critical, crit) < 1e-15);
    CHECK(rep.dt == dt);
    CHECK(rel_diff(p.mass[0], f * m0) < 1e-12);
    CHECK(rel_diff(p.mass[1], f * m0) < 1e-12);
    CHECK(rel_diff(p.inertia[0], f * i0) < 1e-12);
    CHECK(rel_diff(p.inv_mass[0], 1.0 / (f * m0)) < 1e-12);
    // The critical step of the scaled masses is dt / safety exactly.
    CHECK(rel_diff(std::sqrt(f) * crit, dt / 0.8) < 1e-12);

    // Run it from a stretch: stable, and it oscillates with the scaled mass. The leapfrog's
    // own frequency for omega = sqrt(2 k / m_scaled) is (2 / dt) asin(omega dt / 2).
    const double a0 = 1.0e-7;
    p.position[1].x() += a0;
    const double omega = std::sqrt(2.0 * 2.0e9 / (f * m0));
    const double omega_leapfrog = 2.0 / dt * std::asin(0.5 * omega * dt);
    double first_cross = -1.0, last_cross = -1.0, umax = 0.0;
    int crossings = 0;
    double uprev = a0;
    const int steps = 20000;
    for (int s = 0; s < steps; ++s) {
        CHECK_NOTHROW(m.step());
        const double u = p.position[1].x() - p.position[0].x() - 2.0 * r0;
        umax = std::max(umax, std::abs(u));
        if (u * uprev < 0.0) {  // crossing between steps s-1 and s: interpolate
            const double t = (s - 1 + uprev / (uprev - u)) * dt;
            if (first_cross < 0) first_cross = t;
            last_cross = t;
            ++crossings;
        }
        uprev = u;
    }
    REQUIRE(crossings > 100);
    const double period = 2.0 * (last_cross - first_cross) / (crossings - 1);
    MESSAGE("density scaled x" << f << ": period " << period << " s vs leapfrog " << 2 * std::numbers::pi / omega_leapfrog
                               << " s, max |u| " << umax / a0 << " x initial");
    // About 7 steps a period, 2800 periods: linear interpolation of the crossings is good to
    // 1e-3 of a period over the run.
    CHECK(rel_diff(period, 2.0 * std::numbers::pi / omega_leapfrog) < 1e-3);
    // Bounded: the leapfrog amplitude of u stays within 1 / sqrt(1 - (omega dt / 2)^2) of a0.
    CHECK(umax < a0 / std::sqrt(1.0 - 0.25 * omega * omega * dt * dt) * 1.01);

    // Going back to a fine step without scaling restores the nominal masses.
    m.set_time_step(0.5 * crit);
    CHECK(p.mass[0] == m0);
    CHECK(p.inertia[1] == i0);
    CHECK_FALSE(m.time_step_report().density_scaled);
}

TEST_CASE("dynamics: the time step follows bonds and particles added after it was set") {
    // A pair at dt = 1.0 x critical; five more discs bonded around disc 0 raise its
    // stiffness six-fold, so its step falls by sqrt(6)-ish: the next step() re-derives dt
    // (use_critical_fraction) and the run stays stable.
    auto make = [] {
        test::BondModel<> m{law::ParallelBond(material())};
        m.add_particle({{0.0, 0.0}, r0, rho, 0});
        m.add_particle({{2.0 * r0, 0.0}, r0, rho, 0});
        m.bond<law::ParallelBond>(0, 1);
        return m;
    };
    auto ring = [](auto& m) {
        for (int k = 1; k <= 5; ++k) {
            const double a = k * std::numbers::pi / 3.0;
            const auto id = m.add_particle({{2.0 * r0 * std::cos(a), 2.0 * r0 * std::sin(a)}, r0, rho, 0});
            m.template bond<law::ParallelBond>(0, id);
        }
    };
    {
        auto m = make();
        const double dt0 = m.use_critical_fraction(1.0).dt;
        ring(m);
        m.particles().velocity[1] = {1.0e-3, 0.0};
        CHECK_NOTHROW(m.run(2000));
        const double crit = m.critical_time_step().dt;
        CHECK(crit < 0.5 * dt0);
        CHECK(rel_diff(m.dt(), crit) < 1e-15);
    }
    {
        // A fixed dt that no longer fits is refused at the next step, as set_time_step would.
        auto m = make();
        m.set_time_step(0.7 * m.critical_time_step().dt);
        ring(m);
        CHECK_THROWS_WITH_AS(m.step(), doctest::Contains("time step"), InvalidArgument);
    }
    {
        // Density scaling on, then a particle added: its nominal mass is kept with the others
        // (this read past the end of the nominal masses before).
        auto m = make();
        const double crit = m.critical_time_step().dt;
        m.set_time_step(4.0 * crit, {0.8, true});
        const auto id = m.add_particle({{10.0 * r0, 0.0}, r0, rho, 0});
        CHECK(rel_diff(m.critical_time_step().dt, crit) < 1e-15);
        CHECK_NOTHROW(m.step());
        CHECK(rel_diff(m.particles().mass[id], rho * std::numbers::pi * r0 * r0) < 1e-15);  // unconnected: unscaled
        CHECK(m.time_step_report().density_scaled);
        CHECK(rel_diff(m.particles().mass[0], 25.0 * rho * std::numbers::pi * r0 * r0) < 1e-12);  // (4 / 0.8)^2
    }
}
