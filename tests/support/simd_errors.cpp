// See simd_errors.h: compiled once per instruction set, with TESSERA_ISA_NAMESPACE naming it.
#include "support/simd_errors.h"

#include <cfloat>
#include <cmath>
#include <limits>
#include <vector>

#include "support/phong_reference.h"
#include "tessera/framebuffer.h"
#include "shading/phong_shader.h"
#include "tessera/detail/scheduler.h"
#include "tessera/detail/simd.h"

namespace tessera::test::TESSERA_ISA_NAMESPACE {

namespace {

template <class F>
VFloat lanes(F&& f) {
    VFloat v;
    for (int i = 0; i < kSimdLanes; ++i) v[i] = f(i);
    return v;
}

// f over xs, kSimdLanes at a time; visit(x, result) per input.
template <class F, class Visit>
void overLanes(const std::vector<float>& xs, F&& f, Visit&& visit) {
    for (size_t i = 0; i < xs.size(); i += kSimdLanes) {
        const VFloat x = lanes([&](int k) { return xs[std::min(i + size_t(k), xs.size() - 1)]; });
        const VFloat r = f(x);
        for (int k = 0; k < kSimdLanes; ++k) visit(double(x[k]), double(r[k]));
    }
}

// Inputs x in [0, 1]: a uniform grid, a logarithmic sweep down to FLT_MIN, values next to 1, and 0.
std::vector<float> powBases() {
    std::vector<float> xs{0.0f, 1.0f, FLT_MIN, 1e-30f, 1e-10f};
    for (int i = 1; i < 4096; ++i) xs.push_back(float(i) / 4096);
    for (int e = -126; e < 0; ++e) xs.push_back(std::ldexp(1.3f, e));
    float x = 1.0f;
    for (int i = 0; i < 64; ++i) xs.push_back(x = std::nextafter(x, 0.0f));
    for (int i = 1; i < 200; ++i) xs.push_back(1.0f - float(i) * 1e-5f);
    return xs;
}

template <PowMode M>
void measurePow(SimdErrors& out) {
    const std::vector<float> xs = powBases();
    for (int j = 0; j < kPowExponents; ++j) {
        const float y = kPowExponentValues[j];
        PowErrors& e = out.pow[int(M)][j];
        overLanes(
            xs, [&](VFloat x) { return vpow<M>(x, splat(y)); },
            [&](double x, double r) {
                const double want = refPow(x, double(y));
                e.finite = e.finite && std::isfinite(r);
                e.maxAbs = std::max(e.maxAbs, std::abs(r - want));
                if (want >= 1e-6) e.maxRel = std::max(e.maxRel, std::abs(r - want) / want);
            });
        const VFloat r0 = vpow<M>(splat(0.0f), splat(y)), r1 = vpow<M>(splat(1.0f), splat(y));
        e.exactEnds = r0[0] == (y == 0 ? 1.0f : 0.0f) && r1[0] == 1.0f;
    }
}

template <class Fn, class Want>
ModeErrors modeErrors(const std::vector<float>& xs, Fn fn, Want want) {
    ModeErrors e;
    auto track = [&](double& worst) {
        return [&](double x, double r) { worst = std::max(worst, std::abs(r - want(x)) / want(x)); };
    };
    overLanes(
        xs, [&](VFloat x) { return fn.template operator()<RsqrtMode::Exact>(x); }, track(e.exact));
    overLanes(
        xs, [&](VFloat x) { return fn.template operator()<RsqrtMode::Newton>(x); }, track(e.newton));
    overLanes(
        xs, [&](VFloat x) { return fn.template operator()<RsqrtMode::Fast>(x); }, track(e.fast));
    return e;
}

}  // namespace

SimdErrors measureSimd() {
    SimdErrors out;
    out.lanes = kSimdLanes;

    std::vector<float> logInputs;
    for (int i = 0; i < 20000; ++i) logInputs.push_back(std::exp2(-126.0f + 252.0f * float(i) / 20000));
    for (int i = 0; i < 2000; ++i) logInputs.push_back(0.5f + float(i) / 1000);  // around 1, where log2 -> 0
    auto logError = [&](double& worst) {
        return [&](double x, double r) {
            worst = std::max(worst, std::abs(r - std::log2(x)) / std::max(1.0, std::abs(std::log2(x))));
        };
    };
    overLanes(
        logInputs, [](VFloat x) { return log2Poly<4>(x); }, logError(out.log2[0]));
    overLanes(
        logInputs, [](VFloat x) { return log2Poly<3>(x); }, logError(out.log2[1]));
    overLanes(
        logInputs, [](VFloat x) { return log2Poly<2>(x); }, logError(out.log2[2]));

    std::vector<float> expInputs;
    for (int i = 0; i <= 25300; ++i) expInputs.push_back(-126.0f + float(i) / 100);
    auto expError = [&](double& worst) {
        return [&](double z, double r) { worst = std::max(worst, std::abs(r - std::exp2(z)) / std::exp2(z)); };
    };
    overLanes(
        expInputs, [](VFloat z) { return exp2Poly<6>(z); }, expError(out.exp2[0]));
    overLanes(
        expInputs, [](VFloat z) { return exp2Poly<4>(z); }, expError(out.exp2[1]));
    overLanes(
        expInputs, [](VFloat z) { return exp2Poly<2>(z); }, expError(out.exp2[2]));
    out.exp2Ends = exp2Poly<6>(splat(-200.0f))[0] == 0.0f && exp2Poly<6>(splat(0.0f))[0] == 1.0f;

    measurePow<PowMode::Libm>(out);
    measurePow<PowMode::Poly6>(out);
    measurePow<PowMode::Poly4>(out);
    measurePow<PowMode::Poly2>(out);

    std::vector<float> rsqrtInputs;
    for (int i = 0; i < 20000; ++i) rsqrtInputs.push_back(std::exp2(-125.0f + 250.0f * float(i) / 20000));
    for (float x : {FLT_MIN, 1.0f, 2.0f, 4.0f, 0.25f, FLT_MAX / 4}) rsqrtInputs.push_back(x);
    out.rsqrt = modeErrors(
        rsqrtInputs, []<RsqrtMode M>(VFloat x) { return vrsqrt<M>(x); }, [](double x) { return 1.0 / std::sqrt(x); });

    // Under FTZ/DAZ like the render threads: the Newton correction y * (1 - x * y) flushes to 0 for x
    // beyond about 2^114 (results below 2^-114 keep the estimate's error).
    DenormalsAreZero ftz;
    std::vector<float> rcpInputs;
    for (int i = 0; i < 20000; ++i) rcpInputs.push_back(std::exp2(-125.0f + 225.0f * float(i) / 20000));
    for (float x : {FLT_MIN, 1.0f, 3.0f, 1e-30f, 1e30f}) rcpInputs.push_back(x);
    out.rcp = modeErrors(
        rcpInputs, []<RsqrtMode M>(VFloat x) { return vrcp<M>(x); }, [](double x) { return 1.0 / x; });
    const float inf = std::numeric_limits<float>::infinity();
    for (const VFloat r :
         {vrcp<RsqrtMode::Exact>(splat(inf)), vrcp<RsqrtMode::Newton>(splat(inf)), vrcp<RsqrtMode::Fast>(splat(inf))})
        for (int k = 0; k < kSimdLanes; ++k) out.rcpOfInfinity = out.rcpOfInfinity && r[k] >= 0.0f && r[k] <= 3e-39f;
    // 0.5 * a is below FLT_MIN for a < 2^-125: flushed to zero it would cost the Newton step.
    for (float x : {FLT_MIN, 2 * FLT_MIN, 1.5e-38f, 1e-37f, 1e-30f}) {
        const VFloat r = vrsqrt<RsqrtMode::Newton>(splat(x));
        out.rsqrtNewtonFtz =
            std::max(out.rsqrtNewtonFtz, std::abs(r[0] - 1.0 / std::sqrt(double(x))) * std::sqrt(double(x)));
    }
    // The 8-bit encoding: every float within 4096 ulps of each decision point (k + 1/2) / 255, a strided
    // sweep of [0, 1], and values outside it.
    std::vector<float> encodeInputs{-1.0f,
                                    2.0f,
                                    -0.0f,
                                    std::numeric_limits<float>::infinity(),
                                    -std::numeric_limits<float>::infinity(),
                                    std::numeric_limits<float>::quiet_NaN(),
                                    std::numeric_limits<float>::denorm_min(),
                                    1.0f};
    for (int k = 0; k < 255; ++k) {
        float v = float((k + 0.5) / 255.0);
        encodeInputs.push_back(v);
        for (int step = 0; step < 4096; ++step) encodeInputs.push_back(v = std::nextafter(v, 0.0f));
        v = float((k + 0.5) / 255.0);
        for (int step = 0; step < 4096; ++step) encodeInputs.push_back(v = std::nextafter(v, 2.0f));
    }
    for (int i = 0; i <= 1 << 20; ++i) encodeInputs.push_back(float(i) / float(1 << 20));
    for (size_t i = 0; i < encodeInputs.size(); i += kSimdLanes) {
        const VFloat x = lanes([&](int k) { return encodeInputs[std::min(i + size_t(k), encodeInputs.size() - 1)]; });
        const VInt r = encodeUnorm8(x);
        for (int k = 0; k < kSimdLanes; ++k) out.encodeMismatches += r[k] != int32_t(tessera::encodeUnorm8(x[k]));
    }
    // The compares straight to bits: every pair of special values, NaN and signed zeros included.
    const float special[] = {std::numeric_limits<float>::quiet_NaN(),
                             -std::numeric_limits<float>::infinity(),
                             -1.0f,
                             -0.0f,
                             0.0f,
                             std::numeric_limits<float>::denorm_min(),
                             1e-12f,
                             1.0f,
                             std::numeric_limits<float>::max(),
                             std::numeric_limits<float>::infinity()};
    constexpr int kSpecial = sizeof special / sizeof special[0];
    for (int base = 0; base < kSpecial * kSpecial; base += kSimdLanes) {
        const auto pick = [&](int lane, bool second) {
            const int pair = std::min(base + lane, kSpecial * kSpecial - 1);
            return special[second ? pair % kSpecial : pair / kSpecial];
        };
        const VFloat a = lanes([&](int k) { return pick(k, false); }), b = lanes([&](int k) { return pick(k, true); });
        const uint32_t gt = greaterBits(a, b), lt = lessBits(a, b), eq = equalBits(a, b);
        for (int k = 0; k < kSimdLanes; ++k)
            out.compareMismatches += int((gt >> k & 1) != uint32_t(a[k] > b[k])) +
                                     int((lt >> k & 1) != uint32_t(a[k] < b[k])) +
                                     int((eq >> k & 1) != uint32_t(a[k] == b[k]));
        out.compareMismatches += int((gt | lt | eq) >> kSimdLanes != 0);  // no bit beyond the lanes
    }
    out.allLanesMask = kAllLanes<VFloat> == (uint64_t(1) << kSimdLanes) - 1;
    // powInteger on bases whose n-th power lies in [0.01, 1], and its exact ends.
    for (uint32_t n : {1u, 2u, 3u, 5u, 8u, 31u, 32u, 33u, 48u, 100u, 255u, 256u}) {
        for (int i = 0; i < 1024; i += kSimdLanes) {
            VFloat x[1] = {lanes([&](int k) { return float(std::pow(0.01, double(i + k) / 1023.0 / n)); })};
            const VFloat base = x[0];
            powInteger(x, n);
            for (int k = 0; k < kSimdLanes; ++k) {
                const double want = std::pow(double(base[k]), double(n));
                out.powIntegerRel = std::max(out.powIntegerRel, std::abs(x[0][k] - want) / want / (n * 0x1p-24));
                if (n == 32) out.powInteger32Rel = std::max(out.powInteger32Rel, std::abs(x[0][k] - want) / want);
            }
        }
        VFloat zero[1] = {splat(0.0f)}, one[1] = {splat(1.0f)}, half[1] = {splat(0.5f)};
        powInteger(zero, n);
        powInteger(one, n);
        powInteger(half, 0);
        for (int k = 0; k < kSimdLanes; ++k)
            out.powIntegerEnds = out.powIntegerEnds && zero[0][k] == 0.0f && one[0][k] == 1.0f && half[0][k] == 1.0f;
    }
    return out;
}

}  // namespace tessera::test::TESSERA_ISA_NAMESPACE
