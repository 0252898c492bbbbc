// Checkpoint and resume (io/checkpoint.hpp, Model::save_state, run_load_test): a run killed
// with SIGKILL and resumed from its last checkpoint ends bit-identical to one never stopped;
// a checkpoint with one flipped byte, another format version, a cut tail or another scene is
// refused with a message that says which.
#include "test_support.hpp"

#include "crackle/io/checkpoint.hpp"
#include "crackle/io/file.hpp"
#include "crackle/protocol/loading/platens.hpp"

#include <doctest/doctest.h>
#include "test_out.hpp"

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

using namespace crackle;
namespace fs = std::filesystem;

namespace {

using M = test::BondedContactModel<damping::Local>;
constexpr double radius = 0.25e-6, rho = 2500.0, kn = 4e9, ks = 0.8e9;

fs::path scratch(const std::string& name) { return test::fresh_test_dir("checkpoint/" + name); }

// A small bonded lattice with contacts, compressed far enough that bonds break: every part of
// the state (contacts made and dropped, removed bonds, events, walls) is exercised.
struct Scene {
    std::unique_ptr<M> model;
    std::unique_ptr<protocol::Platens<M>> platens;
    explicit Scene(int ny = 12) {
        law::BondMaterial b;
        b.normal_stiffness = kn;
        b.stiffness_ratio = kn / ks;
        b.tensile_strength = 40e6;
        b.shear_strength = 40e6;
        model = std::make_unique<M>(law::LinearContact({kn, ks, 0.5}), law::ParallelBond(b));
        const auto lat = specimen::make_hex_lattice({8, ny, radius, rho, 0});
        for (const auto& x : lat.positions) model->add_particle({x, radius, rho});
        for (const auto& [i, j] : lat.neighbours) model->bond<law::ParallelBond>(i, j);
        platens = std::make_unique<protocol::Platens<M>>(*model, protocol::PlatenOptions{.wall_velocity = 0.2});
        model->use_critical_fraction(0.5);
    }
    protocol::LoadTestResult run(protocol::LoadTestOptions o) {
        protocol::Stage<M> st{"compress", platens->monitor(), {.target_strain = 0.03}};
        o.label = "checkpoint_test";
        o.records_per_stage = 100;
        return protocol::run_load_test(*model, o, {platens.get()}, {st});
    }
};

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

void check_identical(const M& a, const M& b) {
    const auto &pa = a.particles(), &pb = b.particles();
    CHECK(same_bytes(pa.position, pb.position));
    CHECK(same_bytes(pa.velocity, pb.velocity));
    CHECK(same_bytes(pa.force, pb.force));
    CHECK(same_bytes(pa.spin, pb.spin));
    CHECK(a.step_count() == b.step_count());
    CHECK(a.time() == b.time());
    CHECK(a.events().size() == b.events().size());
    CHECK(a.pair_set<law::ParallelBond>().active_count() == b.pair_set<law::ParallelBond>().active_count());
    CHECK(a.pair_set<law::LinearContact>().size() == b.pair_set<law::LinearContact>().size());
}

void check_same_records(const protocol::RecordTable& a, const protocol::RecordTable& b) {
    REQUIRE(a.size() == b.size());
    CHECK(a.names() == b.names());
    for (std::size_t i = 0; i < a.size(); ++i) CHECK(same_bytes(a.row(i), b.row(i)));
}

void flip_byte(const fs::path& p, std::size_t offset) {
    auto bytes = io::read_text_file(p);
    REQUIRE(offset < bytes.size());
    bytes[offset] = static_cast<char>(bytes[offset] ^ 0x10);
    io::write_file_atomically(p, bytes);
}

}  // namespace

TEST_CASE("checkpoint: a run killed with SIGKILL and resumed ends bit-identical to an uninterrupted one") {
    const auto dir = scratch("kill");
    Scene ref;
    auto o = protocol::LoadTestOptions{};
    o.csv = dir / "reference.csv";
    const auto r0 = ref.run(o);
    REQUIRE(r0.complete);
    REQUIRE(r0.steps > 300);
    REQUIRE(ref.model->events().removals() > 0);  // the run breaks bonds: events and removed pairs are state

    const auto ck = dir / "checkpoint.bin";
    const std::int64_t every = 97, kill_after = r0.steps / 2 + 13;  // killed between two checkpoints
    const pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        Scene s;
        auto oc = o;
        oc.csv = dir / "run.csv";
        oc.checkpoint.every = every;
        oc.checkpoint.file = ck;
        oc.on_progress = [&](const protocol::LoadProgress& p) {
            if (p.step >= kill_after) std::raise(SIGKILL);
        };
        try {
            s.run(oc);
        } catch (...) {
        }
        _exit(3);  // not killed: the test below fails on the exit status
    }
    int status = 0;
    REQUIRE(waitpid(pid, &status, 0) == pid);
    REQUIRE(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == SIGKILL);
    REQUIRE(fs::exists(ck));

    Scene s;
    auto oc = o;
    oc.csv = dir / "run.csv";  // holds rows past the checkpoint: written again from it
    oc.checkpoint.file = ck;
    oc.checkpoint.every = every;
    oc.checkpoint.resume_from = ck;
    const auto r1 = s.run(oc);
    CHECK(r1.complete);
    CHECK(r1.resumed_from_step > 0);
    CHECK(r1.resumed_from_step % every == 0);
    CHECK(r1.resumed_from_step > kill_after - 2 * every);  // the kill comes at the first record past kill_after
    CHECK(r1.resumed_from_step < r0.steps);
    CHECK(r1.steps == r0.steps);
    // The per-step peak is part of the saved position: the resumed run finds the same one.
    CHECK(r1.stages.back().step_peak_stress == r0.stages.back().step_peak_stress);
    CHECK(r1.stages.back().step_peak_step == r0.stages.back().step_peak_step);
    CHECK(r1.stages.back().step_peak_stress >= r1.stages.back().peak_stress);
    check_identical(*ref.model, *s.model);
    check_same_records(r0.records, r1.records);
    CHECK(io::read_text_file(dir / "run.csv") == io::read_text_file(dir / "reference.csv"));
}

TEST_CASE("checkpoint: a stop request writes a last checkpoint and the run says it was interrupted") {
    const auto dir = scratch("stop");
    Scene ref;
    const auto r0 = ref.run({});
    volatile std::sig_atomic_t flag = 0;
    Scene s;
    protocol::LoadTestOptions o;
    o.checkpoint.file = dir / "checkpoint.bin";
    o.checkpoint.stop_flag = &flag;
    o.on_progress = [&](const protocol::LoadProgress& p) {
        if (p.step >= 200) flag = 1;  // as the SIGINT/SIGTERM handler of the examples does
    };
    const auto r1 = s.run(o);
    CHECK(r1.interrupted);
    CHECK_FALSE(r1.complete);
    CHECK(r1.checkpoints_written == 1);
    CHECK(r1.steps < r0.steps);
    REQUIRE(r1.warnings.size() == 1);
    CHECK(r1.warnings[0].find("interrupted") != std::string::npos);

    Scene t;
    protocol::LoadTestOptions oc;
    oc.checkpoint.resume_from = dir / "checkpoint.bin";
    const auto r2 = t.run(oc);
    CHECK(r2.complete);
    CHECK(r2.resumed_from_step == s.model->step_count());
    check_identical(*ref.model, *t.model);
    check_same_records(r0.records, r2.records);
}

TEST_CASE("checkpoint: damaged, foreign and mismatched checkpoints are refused") {
    const auto dir = scratch("refuse");
    Scene s;
    volatile std::sig_atomic_t flag = 0;
    protocol::LoadTestOptions o;
    o.checkpoint.file = dir / "good.bin";
    o.checkpoint.stop_flag = &flag;
    o.settings = {{"strain_per_transit", 3.33e-5}, {"dt_factor", 1.0}};
    o.on_progress = [&](const protocol::LoadProgress& p) {
        if (p.step >= 50) flag = 1;
    };
    s.run(o);
    const auto good = dir / "good.bin";
    const auto size = fs::file_size(good);
    auto resume = [&](const fs::path& p, int ny = 12, std::vector<protocol::RunSetting> settings = {}) {
        Scene t(ny);
        protocol::LoadTestOptions oc;
        oc.checkpoint.resume_from = p;
        oc.settings = settings.empty() ? o.settings : settings;
        t.run(oc);
    };
    auto copy = [&](const char* name) {
        const auto p = dir / name;
        fs::copy_file(good, p, fs::copy_options::overwrite_existing);
        return p;
    };

    SUBCASE("one flipped byte in the state") {
        const auto p = copy("flipped.bin");
        flip_byte(p, static_cast<std::size_t>(size / 2));
        CHECK_THROWS_WITH_AS(resume(p), doctest::Contains("checksum mismatch"), io::CheckpointError);
    }
    SUBCASE("another format version") {
        const auto p = copy("version.bin");
        flip_byte(p, 8);  // the version follows the 8-byte magic
        CHECK_THROWS_WITH_AS(resume(p), doctest::Contains("format version 17, this program reads version 1"),
                             io::CheckpointError);
    }
    SUBCASE("a cut tail") {
        const auto p = copy("cut.bin");
        fs::resize_file(p, size - 5);
        CHECK_THROWS_WITH_AS(resume(p), doctest::Contains("truncated or appended"), io::CheckpointError);
    }
    SUBCASE("not a checkpoint, or none") {
        const auto p = dir / "text.bin";
        io::write_file_atomically(p, "step,time\n1,2\n");
        CHECK_THROWS_WITH_AS(resume(p), doctest::Contains("not a crackle checkpoint"), io::CheckpointError);
        CHECK_THROWS_WITH_AS(resume(dir / "missing.bin"), doctest::Contains("no such file"), io::CheckpointError);
    }
    SUBCASE("other run settings: a build whose defaults moved cannot continue an old run at the new rate") {
        CHECK_THROWS_WITH_AS(resume(good, 12, {{"strain_per_transit", 1.11e-5}, {"dt_factor", 1.0}}),
                             doctest::Contains("strain_per_transit was 3.33e-05 when the run started and is 1.11e-05 now"),
                             io::CheckpointError);
        CHECK_THROWS_WITH_AS(resume(good, 12, {{"strain_per_transit", 3.33e-5}, {"dt_factor", 0.8}}),
                             doctest::Contains("dt_factor was 1 when"), io::CheckpointError);
        CHECK_THROWS_WITH_AS(resume(good, 12, {{"strain_per_transit", 3.33e-5}}),
                             doctest::Contains("setting dt_factor = 1, which this run does not have"), io::CheckpointError);
        CHECK_THROWS_WITH_AS(resume(good, 12, {{"strain_per_transit", 3.33e-5}, {"dt_factor", 1.0}, {"damping", 0.7}}),
                             doctest::Contains("setting damping = 0.7 is not in it"), io::CheckpointError);
        CHECK_NOTHROW(resume(good));  // the same settings: it continues
    }
    SUBCASE("another time step: the step the options set is checked before the checkpoint's is restored") {
        Scene t;
        t.model->use_critical_fraction(0.4);  // the run started at 0.5
        protocol::LoadTestOptions oc;
        oc.checkpoint.resume_from = good;
        oc.settings = o.settings;
        CHECK_THROWS_WITH_AS(t.run(oc), doctest::Contains("dt_s was"), io::CheckpointError);
    }
    SUBCASE("another scene") {
        CHECK_THROWS_WITH_AS(resume(good, 14), doctest::Contains("particles, this model"), InvalidArgument);
    }
    SUBCASE("the model's state round-trips on its own") {
        io::ByteWriter w;
        s.model->save_state(w);
        Scene t;
        io::ByteReader r(w.bytes());
        t.model->restore_state(r);
        r.expect_end();
        check_identical(*s.model, *t.model);
    }
}

TEST_CASE("checkpoint: the same values give the same bytes, whatever a struct's padding held") {
    using State = law::LinearContact::State;  // two doubles and a bool: seven bytes of padding
    static_assert(sizeof(State) > 2 * sizeof(double) + sizeof(bool));
    auto written = [](unsigned char garbage) {
        std::vector<State> v(3);
        std::memset(static_cast<void*>(v.data()), garbage, v.size() * sizeof(State));
        for (std::size_t k = 0; k < v.size(); ++k) {
            v[k].normal_force = 1.5 * static_cast<double>(k);
            v[k].shear_force = -0.25;
            v[k].sliding = k == 1;
        }
        io::ByteWriter w;
        w.put(v);
        w.put(v[1]);
        return w.bytes();
    };
    const std::string a = written(0xAB), b = written(0xCD);
    CHECK(a.size() == sizeof(std::uint64_t) + 4 * sizeof(State));
    CHECK(a == b);
    // And the values survive the round trip.
    io::ByteReader r(a, "padding test");
    std::vector<State> back;
    r.get(back);
    REQUIRE(back.size() == 3);
    CHECK(back[2].normal_force == 3.0);
    CHECK(back[1].sliding);
    CHECK(r.take<State>().shear_force == -0.25);
}
