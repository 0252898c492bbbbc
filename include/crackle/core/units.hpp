#pragma once
// SI inside. These literals and helpers only make call sites readable: 0.25_um, 4_GPa.
namespace crackle::units {

constexpr double micrometre = 1e-6;
constexpr double millimetre = 1e-3;
constexpr double gigapascal = 1e9;
constexpr double megapascal = 1e6;

constexpr double operator""_m(long double v) { return static_cast<double>(v); }
constexpr double operator""_mm(long double v) { return static_cast<double>(v) * millimetre; }
constexpr double operator""_um(long double v) { return static_cast<double>(v) * micrometre; }
constexpr double operator""_um(unsigned long long v) { return static_cast<double>(v) * micrometre; }
constexpr double operator""_GPa(long double v) { return static_cast<double>(v) * gigapascal; }
constexpr double operator""_GPa(unsigned long long v) { return static_cast<double>(v) * gigapascal; }
constexpr double operator""_MPa(long double v) { return static_cast<double>(v) * megapascal; }
constexpr double operator""_MPa(unsigned long long v) { return static_cast<double>(v) * megapascal; }
constexpr double operator""_mm_per_s(long double v) { return static_cast<double>(v) * millimetre; }
constexpr double operator""_mm_per_s(unsigned long long v) { return static_cast<double>(v) * millimetre; }

constexpr double to_um(double metres) { return metres / micrometre; }
constexpr double to_GPa(double pascals) { return pascals / gigapascal; }
constexpr double to_MPa(double pascals) { return pascals / megapascal; }

}  // namespace crackle::units
