#pragma once
// Errors that say what was wrong: the parameter and its value, or where a run went unstable.
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace crackle {

// A caller passed a value that cannot be used. The message names the parameter and value.
class InvalidArgument : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

// The integration produced a non-finite or runaway value; says step, particle and quantity.
class InstabilityError : public std::runtime_error {
public:
    InstabilityError(std::int64_t step, std::int64_t particle, std::string quantity, double value)
        : std::runtime_error(fmt::format(
              "simulation unstable at step {}: particle {} has {} = {} (time step too large, "
              "or a stiffness/mass out of range)",
              step, particle, quantity, value)),
          step_(step), particle_(particle), quantity_(std::move(quantity)) {}
    std::int64_t step() const { return step_; }
    std::int64_t particle() const { return particle_; }
    const std::string& quantity() const { return quantity_; }

private:
    std::int64_t step_;
    std::int64_t particle_;
    std::string quantity_;
};

// A generator (packing, fibre placement, equilibration) gave up after its iteration limit.
class IterationLimitError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

[[noreturn]] inline void throw_invalid(std::string_view parameter, double value, std::string_view why) {
    throw InvalidArgument(fmt::format("invalid {} = {}: {}", parameter, value, why));
}

inline double require_positive(std::string_view parameter, double value) {
    if (!(value > 0.0) || !std::isfinite(value)) throw_invalid(parameter, value, "must be a finite number > 0");
    return value;
}

inline double require_non_negative(std::string_view parameter, double value) {
    if (!(value >= 0.0) || !std::isfinite(value)) throw_invalid(parameter, value, "must be a finite number >= 0");
    return value;
}

inline double require_finite(std::string_view parameter, double value) {
    if (!std::isfinite(value)) throw_invalid(parameter, value, "must be finite");
    return value;
}

inline double require_in_range(std::string_view parameter, double value, double lo, double hi) {
    if (!(value >= lo && value <= hi))
        throw InvalidArgument(fmt::format("invalid {} = {}: must lie in [{}, {}]", parameter, value, lo, hi));
    return value;
}

}  // namespace crackle
