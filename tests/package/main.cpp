// The smallest downstream program: two bonded discs, one pulled away at constant speed.
// It checks the bond force against the hand value F = kn A du (paper Eq 5) and that a
// threaded step gives the serial step's forces bit for bit; exit status 0 means both hold.
#include <crackle/crackle.hpp>

#include <cmath>
#include <cstdio>

using TwoDiscs = crackle::Model<crackle::Dim<2>, crackle::storage::SoA, crackle::neighbour::CellList,
                                crackle::Laws<crackle::law::LinearContact, crackle::law::ParallelBond>,
                                crackle::integrate::Leapfrog<crackle::damping::None>>;

namespace {

constexpr double radius = 1.0e-3;  // m
constexpr double speed = 1.0;      // m/s, disc 1 along +x
constexpr int steps = 50;

// Returns the force on disc 1 after `steps` steps.
double pull(int threads, double& dt) {
    crackle::law::BondMaterial bond;
    bond.normal_stiffness_per_area = 1.0e12;  // k̄n, Pa/m: kn A = 1e12 x 2 r = 2e9 N/m
    TwoDiscs m{crackle::law::LinearContact({1.0e9, 1.0e9, 0.5}), crackle::law::ParallelBond(bond)};
    m.add_particle({{0.0, 0.0}, radius, 2500.0});
    m.add_particle({{2.0 * radius, 0.0}, radius, 2500.0});
    for (auto& f : m.particles().fixity) f = crackle::fix_all;  // both held at prescribed velocities
    m.particles().velocity[1] = {speed, 0.0};
    m.bond<crackle::law::ParallelBond>(0, 1);
    m.set_threads(threads);
    dt = m.use_critical_fraction(0.5).dt;
    m.run(steps);
    return m.particles().force[1].x();
}

}  // namespace

int main() {
    double dt = 0.0;
    const double serial = pull(1, dt);
    const double threaded = pull(2, dt);
    // The last step computed its forces with steps - 1 moves done; the bond pulls disc 1 back.
    const double expected = -2.0e9 * (steps - 1) * speed * dt;
    std::printf("force on disc 1: %.17g N (hand %.17g N), threaded %.17g N\n", serial, expected, threaded);
    if (!(std::abs(serial - expected) <= 1e-9 * std::abs(expected))) {
        std::fprintf(stderr, "bond force differs from kn A du\n");
        return 1;
    }
    if (threaded != serial) {
        std::fprintf(stderr, "threaded and serial steps differ\n");
        return 1;
    }
    return 0;
}
