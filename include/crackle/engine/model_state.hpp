#pragma once
// A Model's checkpoint section (io/checkpoint.hpp): a header that names the composition and
// the particle count, then the parts of the state in one fixed order. Model lists its parts
// once for writing and once for reading; how each part is written is decided here by what it
// is (a component with save_state / restore_state, a tuple of pair sets, a vector of walls,
// or a plain value), so the two lists cannot drift apart in format.
// The state is everything a step reads: particles, every pair set, walls, the event log, the
// time-step control, the rebuild reference, time and step counters. Not the laws' materials,
// the integrator's settings or the thread count: those come from the program's options.
#include "crackle/core/error.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

namespace crackle {

// D, rotation, and each law with the sizes of its Params and State: two compositions that
// could read each other's bytes wrongly never share a name.
template <int D, bool Rotation, class... L>
std::string composition_name() {
    std::string c = fmt::format("{}D{}", D, Rotation ? "+rotation" : "");
    ((c += fmt::format(" {}({},{})", L::name, sizeof(typename L::Params), sizeof(typename L::State))), ...);
    return c;
}

template <class Out>
void write_model_header(Out& out, const std::string& composition, std::size_t particles) {
    out.tag("model");
    out.put(composition);
    out.put(static_cast<std::uint64_t>(particles));
}

// Refuses a checkpoint of another composition or particle count, naming both.
template <class In>
void read_model_header(In& in, const std::string& composition, std::size_t particles) {
    in.expect_tag("model");
    const auto comp = in.template take<std::string>();
    if (comp != composition)
        throw InvalidArgument(fmt::format("{}: written by another composition ({}); this model is {}", in.source(), comp,
                                          composition));
    const auto n = in.template take<std::uint64_t>();
    if (n != particles)
        throw InvalidArgument(fmt::format("{}: holds {} particles, this model {}: resume with the options the run "
                                          "started with", in.source(), n, particles));
}

namespace detail {
template <class T>
struct is_tuple : std::false_type {};
template <class... T>
struct is_tuple<std::tuple<T...>> : std::true_type {};
template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};

template <class Out, class T>
void save_part(Out& out, const T& part) {
    if constexpr (is_tuple<T>::value) std::apply([&](const auto&... p) { (save_part(out, p), ...); }, part);
    else if constexpr (is_vector<T>::value) {
        out.put(static_cast<std::uint64_t>(part.size()));
        for (const auto& p : part) save_part(out, p);
    } else if constexpr (requires { part.save_state(out); }) part.save_state(out);
    else out.put(part);
}
template <class In, class T>
void restore_part(In& in, T& part) {
    if constexpr (is_tuple<T>::value) std::apply([&](auto&... p) { (restore_part(in, p), ...); }, part);
    else if constexpr (is_vector<T>::value) {
        part.resize(static_cast<std::size_t>(in.template take<std::uint64_t>()));
        for (auto& p : part) restore_part(in, p);
    } else if constexpr (requires { part.restore_state(in); }) part.restore_state(in);
    else in.get(part);
}
}  // namespace detail

template <class Out, class... Parts>
void save_parts(Out& out, const Parts&... parts) {
    (detail::save_part(out, parts), ...);
}
template <class In, class... Parts>
void restore_parts(In& in, Parts&... parts) {
    (detail::restore_part(in, parts), ...);
}

}  // namespace crackle
