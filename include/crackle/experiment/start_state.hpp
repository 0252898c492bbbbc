#pragma once
// Checkpoints of a test that prepares its RVE before the load (the packing walls backed away
// and removed, the RVE relaxed: transverse_test.hpp, biaxial.hpp). The load test's checkpoint
// (protocol::CheckpointOptions) holds the state from the load on; the prepared state is kept
// once, beside it, in start_checkpoint(file) ("checkpoint.bin" -> "checkpoint_start.bin"),
// with what the preparation reported. A resume restores it instead of preparing again, builds
// the loadings from it exactly as the first run did, and hands the load test its checkpoint;
// when that does not exist yet (killed before the first one), the load starts afresh from the
// prepared state, which gives the same run.
#include "crackle/io/checkpoint.hpp"
#include "crackle/protocol/load_test_state.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace crackle::experiment {

inline std::filesystem::path start_checkpoint(const std::filesystem::path& load_checkpoint) {
    auto p = load_checkpoint;
    return p.replace_filename(p.stem().string() + "_start" + p.extension().string());
}

// What the preparation (the packing walls' release, wall_release.hpp) reported, to be reported
// again by a resumed run.
struct Preparation {
    std::size_t walls = 0;        // packing walls removed
    long release_steps = 0;       // steps while they backed away
    long relax_steps = 0;         // steps relaxing the RVE once they were gone
    std::size_t events = 0;       // pair events meanwhile (not counted in the test)
    std::vector<std::string> warnings;
};

namespace detail {
inline void put(io::ByteWriter& out, const Preparation& p) {
    out.put(static_cast<std::uint64_t>(p.walls)), out.put(static_cast<std::int64_t>(p.release_steps));
    out.put(static_cast<std::int64_t>(p.relax_steps)), out.put(static_cast<std::uint64_t>(p.events)), out.put(p.warnings);
}
inline Preparation take_preparation(io::ByteReader& in) {
    Preparation p;
    p.walls = static_cast<std::size_t>(in.take<std::uint64_t>());
    p.release_steps = static_cast<long>(in.take<std::int64_t>());
    p.relax_steps = static_cast<long>(in.take<std::int64_t>());
    p.events = static_cast<std::size_t>(in.take<std::uint64_t>());
    in.get(p.warnings);
    return p;
}
}  // namespace detail

// Prepares the model (prepare() returns its report) or, when ck.resume_from is set, restores
// the prepared state and report from start_checkpoint(ck.resume_from). `label` and `kind` name
// the test: a start state of another test is refused. Writes the start state when ck.file is set.
template <class M, class Prepare>
Preparation prepare_or_restore(M& model, const protocol::CheckpointOptions& ck, std::string_view label,
                               std::string_view kind, Prepare&& prepare) {
    if (!ck.resume_from.empty()) {
        auto in = io::read_checkpoint(start_checkpoint(ck.resume_from));
        in.expect_tag("start_state/2");  // 2: the report as named numbers
        const auto l = in.take<std::string>(), k = in.take<std::string>();
        if (l != label || k != kind)
            throw io::CheckpointError(fmt::format("{}: written by {} '{}', this run is {} '{}': resume with the options "
                                                  "the run started with", in.source(), k, l, kind, label));
        Preparation p = detail::take_preparation(in);
        model.restore_state(in);
        in.expect_end();
        return p;
    }
    Preparation p = prepare();
    if (!ck.file.empty()) {
        io::ByteWriter out;
        out.tag("start_state/2");
        out.put(std::string(label)), out.put(std::string(kind)), detail::put(out, p);
        model.save_state(out);
        io::write_checkpoint(start_checkpoint(ck.file), out);
    }
    return p;
}

// The load test's checkpoint options: the resume dropped when its file does not exist yet
// (the start state was restored instead).
inline protocol::CheckpointOptions load_checkpoint(protocol::CheckpointOptions ck) {
    if (!ck.resume_from.empty() && !std::filesystem::exists(ck.resume_from)) ck.resume_from.clear();
    return ck;
}

}  // namespace crackle::experiment
