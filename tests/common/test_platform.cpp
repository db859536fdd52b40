// The arithmetic the shared code relies on, checked bit for bit against numpy on the host
// and on the Cortex-M4 (hardware single precision, software double, newlib's libm and
// printf). A difference here would make host and target results of common/ diverge.
//
// The self-test's mutant image (KINELOG_SELFTEST_MUTANT) changes one golden value, so
// the QEMU run provably reports a failure when a golden value is wrong.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "golden/platform.hpp"
#include "ktest.hpp"

namespace {

namespace g = golden::platform;

#ifdef KINELOG_SELFTEST_MUTANT
constexpr std::uint64_t kSqrt2Golden = g::kF64Sqrt2Bits ^ 1u;  // one ulp off
#else
constexpr std::uint64_t kSqrt2Golden = g::kF64Sqrt2Bits;
#endif

std::uint32_t bits(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

std::uint64_t bits(double d) {
    std::uint64_t u;
    std::memcpy(&u, &d, sizeof u);
    return u;
}

// Volatile operands keep the compiler from folding the operations at build time: the
// point is what the target's FPU and run-time library compute.
volatile float v_one_f = 1.0f, v_three_f = 3.0f, v_two_f = 2.0f;
volatile float v_a_f = 0.1f, v_b_f = 0.7f, v_c_f = -0.07f, v_tiny_f = 1e-40f;
volatile double v_one = 1.0, v_three = 3.0, v_two = 2.0, v_p1 = 0.1, v_p2 = 0.2;
volatile std::int64_t v_i64 = -0x123456789ABCDEFLL;
volatile std::uint64_t v_u64 = 0xFEDCBA9876543210ULL;

}  // namespace

KTEST(platform, float_basic_operations_are_correctly_rounded) {
    KEXPECT_EQ(bits(v_one_f / v_three_f), g::kF32OneThirdBits);
    KEXPECT_EQ(bits(std::sqrt(v_two_f)), g::kF32Sqrt2Bits);
    KEXPECT_EQ(bits(v_tiny_f), g::kF32DenormalBits);
    KEXPECT_EQ(bits(v_tiny_f * 1.0f), g::kF32DenormalBits);
}

KTEST(platform, float_multiply_add_is_not_contracted) {
    const float product = v_a_f * v_b_f;
    KEXPECT_EQ(bits(product + v_c_f), g::kF32MulAddBits);
}

KTEST(platform, double_operations_are_correctly_rounded) {
    KEXPECT_EQ(bits(v_one / v_three), g::kF64OneThirdBits);
    KEXPECT_EQ(bits(std::sqrt(static_cast<double>(v_two))), kSqrt2Golden);
    KEXPECT_EQ(bits(v_p1 + v_p2), g::kF64SumBits);
}

KTEST(platform, integer_64_bit_division) {
    KEXPECT_EQ(v_i64 / 12345, g::kI64Quotient);
    KEXPECT_EQ(v_u64 % 1000003u, g::kU64Remainder);
}

KTEST(platform, libm_within_two_ulp) {
    KEXPECT_NEAR(std::sin(static_cast<double>(v_p1) * 5.0), g::kSinHalf, 2.3e-16);
    KEXPECT_NEAR(std::atan2(-3.0 * v_p1, -8.0 * v_p1), g::kAtan2, 1.8e-15);
    KEXPECT_NEAR(std::exp(-static_cast<double>(v_one)), g::kExpMinus1, 1.2e-16);
}

KTEST(platform, printf_formats_floating_point) {
    char text[32];
    std::snprintf(text, sizeof text, "%g %g %.17g", static_cast<double>(v_p1), 1e-5,
                  static_cast<double>(v_p1));
    KEXPECT(std::strcmp(text, "0.1 1e-05 0.10000000000000001") == 0);
}
