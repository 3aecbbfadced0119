#pragma once
// The engine's vector arithmetic, in one place: exp and log as branch-free polynomials that the
// compiler vectorises (std::exp and std::log are scalar library calls), and the macro that
// compiles a hot function once per x86-64 instruction-set level.
//
// std::sqrt vectorises too: the pgm target is compiled with -fno-math-errno (pgm/CMakeLists.txt),
// without which GCC keeps every square root a scalar call that may set errno.

#include <bit>
#include <cstdint>

// One copy of the function per instruction-set level (AVX-512, AVX2, baseline x86-64); the
// dynamic loader picks the best the CPU has (GNU ifunc). Elsewhere the baseline copy is all.
// Defining PGM_NO_VECTOR_CLONES compiles one copy for the build's own -march: how the figures
// of an AVX2-only machine (-march=x86-64-v3) are measured on one with AVX-512 (bench/README.md).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(PGM_NO_VECTOR_CLONES)
#define PGM_VECTOR_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define PGM_VECTOR_CLONES
#endif

namespace pgm::detail {

// exp(x) for x <= 0 to within 2 ulp; 0 for x < -707 (where exp(x) < 1e-307) and for -inf or NaN.
// Cody-Waite reduction x = k ln2 + r, |r| <= ln2/2, a degree-13 Taylor polynomial for exp(r)
// (truncation error below 1e-17) and 2^k put straight into the exponent bits.
inline double exp_nonpositive(double x) {
  constexpr double kLog2e = 1.4426950408889634;
  constexpr double kShift = 0x1.8p52;  // adding it rounds to an integer held in the low bits
  constexpr double kLn2Hi = 0x1.62e42fee00000p-1;
  constexpr double kLn2Lo = 0x1.a39ef35793c76p-33;
  const bool in_range = x >= -707.0;  // false for NaN and -inf too
  const double xc = in_range ? x : -707.0;
  const double t = xc * kLog2e + kShift;
  const double k = t - kShift;
  const double r = (xc - k * kLn2Hi) - k * kLn2Lo;
  double p = 1.0 / 6227020800.0;
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  // The low bits of t hold k (two's complement); shifted into the exponent they multiply by 2^k.
  // k >= -1020 here, so the result stays a normal number.
  const std::uint64_t scale = std::bit_cast<std::uint64_t>(t) << 52;
  const double v = std::bit_cast<double>(std::bit_cast<std::uint64_t>(p) + scale);
  return in_range ? v : 0.0;
}

// log(x) for a positive normal x to within 2 ulp: x = 2^e f with f in [sqrt(1/2), sqrt(2)), and
// log f = 2 atanh((f - 1) / (f + 1)) by its series (11 terms: truncation below 1e-18).
inline double log_normal(double x) {
  constexpr double kLn2Hi = 0x1.62e42fee00000p-1;
  constexpr double kLn2Lo = 0x1.a39ef35793c76p-33;
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  // Exponent and mantissa, with the mantissa moved to [sqrt(1/2), sqrt(2)).
  const std::uint64_t mantissa = bits & ((std::uint64_t{1} << 52) - 1);
  const bool high = mantissa > 0x6a09e667f3bcdULL;  // f > sqrt(2)
  // The biased exponent as a double without an integer conversion (which would not vectorise):
  // 2^52 + k has the bits of 2^52 with k in the mantissa.
  const std::uint64_t biased = (bits >> 52) + (high ? 1 : 0);
  const double e = std::bit_cast<double>(biased | 0x4330000000000000ULL) - (0x1p52 + 1023.0);
  const double f =
      std::bit_cast<double>(mantissa | (high ? 0x3fe0000000000000ULL : 0x3ff0000000000000ULL));
  const double z = (f - 1.0) / (f + 1.0);
  const double z2 = z * z;
  double p = 1.0 / 23.0;
  p = p * z2 + 1.0 / 21.0;
  p = p * z2 + 1.0 / 19.0;
  p = p * z2 + 1.0 / 17.0;
  p = p * z2 + 1.0 / 15.0;
  p = p * z2 + 1.0 / 13.0;
  p = p * z2 + 1.0 / 11.0;
  p = p * z2 + 1.0 / 9.0;
  p = p * z2 + 1.0 / 7.0;
  p = p * z2 + 1.0 / 5.0;
  p = p * z2 + 1.0 / 3.0;
  const double log_f = 2.0 * z + 2.0 * z * z2 * p;
  return e * kLn2Hi + (e * kLn2Lo + log_f);
}

}  // namespace pgm::detail
