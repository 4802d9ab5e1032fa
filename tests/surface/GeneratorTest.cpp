// Generator and spectrum checks mirroring the table in surface.md section 4.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include <agedem/surface/PowerSpectrum.hpp>
#include <agedem/surface/Statistics.hpp>
#include <agedem/surface/SurfaceGenerator.hpp>

namespace agedem::surface {
namespace {

constexpr double kPi = std::numbers::pi;

PsdParameters paperParams(int grid) {
    PsdParameters p;
    p.hurst = 0.8;
    p.rollOff = 0.5e6;     // 1/m
    p.rmsHeight = 621e-9;  // m
    p.size = 50e-6;        // m
    p.grid = grid;
    return p;
}

double relErr(double a, double b) {
    return std::abs(a - b) / std::abs(b);
}

// Realised RMS of the periodic field equals the target (fixed amplitudes + Parseval C0 +
// self-conjugate modes at full magnitude), for even and odd grids including the Nyquist cut.
TEST(SurfaceGenerator, RealisedRmsEqualsTargetEvenAndOdd) {
    for (int n : {2, 3, 16, 63, 64, 127, 128}) {
        PsdParameters p = paperParams(n);
        p.rollOff = std::min(p.rollOff, 0.5 * p.nyquist());  // tiny grids: keep q_r < q_s
        const SurfaceGenerator gen(p);
        const HeightMap h = gen.generate(7);
        EXPECT_LT(relErr(h.rmsAboutZero(), 621e-9), 1e-10) << "n = " << n;
        EXPECT_LT(std::abs(h.mean()), 1e-12 * 621e-9) << "n = " << n;  // q = 0 left out
        EXPECT_LT(relErr(gen.psd().discreteVariance(), 621e-9 * 621e-9), 1e-12);
    }
}

TEST(SurfaceGenerator, RealisedRmsEqualsTargetWithShortCutoff) {
    PsdParameters p = paperParams(96);
    p.shortCutoff = 4e6;  // well below the Nyquist 6.03e6 1/m
    const HeightMap h = SurfaceGenerator(p).generate(3);
    EXPECT_LT(relErr(h.rmsAboutZero(), 621e-9), 1e-10);
}

// r2c of the output returns |h~|^2 = C A on every retained mode and nothing elsewhere; this
// also proves the c2r input was Hermitian (a non-Hermitian input would leak power).
TEST(SurfaceGenerator, EveryModeCarriesTheModelPower) {
    for (int n : {32, 33}) {
        PsdParameters p = paperParams(n);
        p.shortCutoff = 0.8 * p.nyquist();
        const SurfaceGenerator gen(p);
        const PowerSpectrum spec(gen.generate(11));
        const double cMax = gen.psd().plateau();
        int retained = 0;
        for (int ky = 0; ky < n; ++ky) {
            for (int kx = 0; kx <= n / 2; ++kx) {
                const double q = std::hypot(spec.qx(kx), spec.qy(ky));
                const double model = gen.psd().value(q);
                if (model > 0.0) {
                    ++retained;
                    EXPECT_LT(relErr(spec.at(kx, ky), model), 1e-9) << kx << "," << ky;
                } else {
                    EXPECT_LT(spec.at(kx, ky), 1e-20 * cMax) << kx << "," << ky;
                }
            }
        }
        EXPECT_GT(retained, n * n / 4);
    }
}

// The Nyquist cut q_s = pi / l must keep the axis Nyquist modes and drop the corners.
TEST(SurfaceGenerator, IsotropicCutoffDropsCornerModes) {
    const SurfaceGenerator gen(paperParams(64));
    const PowerSpectrum spec(gen.generate(5));
    EXPECT_GT(spec.at(32, 0), 0.0);  // |q| = pi / l exactly: retained
    // Corner |q| = sqrt(2) pi / l: dropped (only FFT round-off remains).
    EXPECT_LT(spec.at(32, 32), 1e-20 * gen.psd().plateau());
    EXPECT_DOUBLE_EQ(gen.psd().realisedShortCutoff(), gen.parameters().nyquist());
}

// Exact amplitudes: a mode-wise log-log fit over [1.5 q_r, 0.7 q_s] recovers H and C0.
TEST(SurfaceGenerator, HurstAndC0RecoveredByFit) {
    for (double hurst : {0.3, 0.8, 1.0}) {
        PsdParameters p = paperParams(256);
        p.hurst = hurst;
        const SurfaceGenerator gen(p);
        const PowerSpectrum spec(gen.generate(1));
        SpectrumWindow w;
        w.qMin = 1.5 * p.rollOff;
        w.qMax = 0.7 * gen.psd().shortCutoff();
        const PsdFit fit = spec.fit(w);
        EXPECT_NEAR(fit.hurst, hurst, 1e-4);
        EXPECT_LT(relErr(fit.c0, gen.psd().c0()), 1e-3);
        EXPECT_GT(fit.modes, 1000.0);
    }
}

TEST(SurfaceGenerator, SameSeedIsBitIdenticalDifferentSeedDiffers) {
    const SurfaceGenerator gen(paperParams(64));
    const HeightMap a = gen.generate(42);
    const HeightMap b = SurfaceGenerator(paperParams(64)).generate(42);
    const HeightMap c = gen.generate(43);
    ASSERT_EQ(a.heights().size(), b.heights().size());
    EXPECT_EQ(a.heights(), b.heights());  // bitwise equal doubles
    int differing = 0;
    for (std::size_t i = 0; i < a.heights().size(); ++i) {
        if (a.heights()[i] != c.heights()[i]) ++differing;
    }
    EXPECT_GT(differing, static_cast<int>(a.heights().size()) * 9 / 10);
}

// Portability: the phase stream is std::mt19937_64 raw output (fixed by the standard: its
// 10000th output from the default seed is 9981545732273789042) mapped by our own formula.
TEST(SurfaceGenerator, PhaseMappingIsPortable) {
    std::mt19937_64 engine;
    engine.discard(9999);
    EXPECT_EQ(engine(), 9981545732273789042ULL);
    EXPECT_EQ(SurfaceGenerator::phaseFromRaw(0), 0.0);
    EXPECT_LT(SurfaceGenerator::phaseFromRaw(~0ULL), 2.0 * kPi);
    EXPECT_DOUBLE_EQ(SurfaceGenerator::phaseFromRaw(1ULL << 63), kPi);
}

// A golden surface: catches any change of the phase stream (e.g. switching to a std
// distribution, which is implementation-defined). Values recorded from this implementation;
// the tolerance only absorbs FFT round-off differences between FFTW builds.
TEST(SurfaceGenerator, GoldenValuesForSeedOne) {
    PsdParameters p = paperParams(8);
    const HeightMap h = SurfaceGenerator(p).generate(1);
    const double expected[4] = {3.7709637782982573e-07, 9.1106983433095652e-07,
                                7.1134918376903146e-07, -9.398965642835407e-08};
    const int ix[4] = {0, 3, 5, 7};
    const int iy[4] = {0, 1, 4, 6};
    for (int i = 0; i < 4; ++i) {
        EXPECT_NEAR(h.at(ix[i], iy[i]), expected[i], 1e-12 * 621e-9) << i;
    }
}

// The documented recipe, written out independently with a naive inverse DFT (Eq. 9): one
// mt19937_64 draw per half-spectrum entry (ky-major), random phase on free entries, random sign
// (top bit) on self-conjugate ones, conjugates filled in. Any change of layout is caught.
TEST(SurfaceGenerator, MatchesNaiveReferenceImplementation) {
    for (int n : {7, 8}) {
        PsdParameters p = paperParams(n);
        p.rollOff = 0.3 * p.nyquist();
        const SurfaceGenerator gen(p);
        const HeightMap h = gen.generate(99);
        const int nh = n / 2 + 1;
        const double area = p.size * p.size;
        const double dq = 2.0 * kPi / p.size;
        std::vector<std::complex<double>> full(static_cast<std::size_t>(n * n));
        std::mt19937_64 engine(99);
        auto sidx = [n](int k) { return 2 * k <= n ? k : k - n; };
        for (int ky = 0; ky < n; ++ky) {
            for (int kx = 0; kx < nh; ++kx) {
                const std::uint64_t raw = engine();
                const double q = dq * std::hypot(sidx(kx), sidx(ky));
                const double amp = std::sqrt(gen.psd().value(q) * area);
                const int cx = (n - kx) % n;
                const int cy = (n - ky) % n;
                std::complex<double> v;
                if (cx == kx && cy == ky) {
                    v = (raw >> 63) ? -amp : amp;
                } else if (cx == kx && cy < ky) {
                    continue;  // filled as the conjugate of its partner
                } else {
                    v = std::polar(amp,
                                   2.0 * kPi * static_cast<double>(raw >> 11) / 9007199254740992.0);
                }
                full[static_cast<std::size_t>(ky * n + kx)] = v;
                full[static_cast<std::size_t>(cy * n + cx)] = std::conj(v);
            }
        }
        double worst = 0.0;
        for (int iy = 0; iy < n; ++iy) {
            for (int ix = 0; ix < n; ++ix) {
                std::complex<double> sum = 0.0;
                for (int ky = 0; ky < n; ++ky) {
                    for (int kx = 0; kx < n; ++kx) {
                        sum += full[static_cast<std::size_t>(ky * n + kx)] *
                               std::polar(1.0, 2.0 * kPi * (kx * ix + ky * iy) / n);
                    }
                }
                EXPECT_LT(std::abs(sum.imag()) / area, 1e-12 * p.rmsHeight);
                worst = std::max(worst, std::abs(sum.real() / area - h.at(ix, iy)));
            }
        }
        EXPECT_LT(worst, 1e-12 * p.rmsHeight) << "n = " << n;
    }
}

// Isotropy: PSDs averaged in four direction sectors agree bin by bin (with exact amplitudes
// the only difference is which lattice modes fall in a bin) and above q_s every sector is
// empty; a square (non-isotropic) cutoff would leave power in the diagonal sectors there.
TEST(SurfaceGenerator, SectorPsdsAgree) {
    PsdParameters p = paperParams(256);
    const SurfaceGenerator gen(p);
    const PowerSpectrum spec(gen.generate(9));
    const double qs = gen.psd().shortCutoff();
    std::vector<RadialPsd> sectors;
    std::vector<PsdFit> fits;
    for (int s = 0; s < 4; ++s) {
        SpectrumWindow w;
        w.qMin = 2.0 * p.rollOff;  // enough modes per bin in every sector
        w.angleMin = s * kPi / 4.0;
        w.angleMax = (s + 1) * kPi / 4.0;
        sectors.push_back(spec.radial(30, w));
        w.qMax = qs;
        fits.push_back(spec.fit(w));
    }
    for (int s = 1; s < 4; ++s) {
        ASSERT_EQ(sectors[s].q.size(), sectors[0].q.size());
        EXPECT_NEAR(fits[s].hurst, fits[0].hurst, 1e-9);
        for (std::size_t b = 0; b < sectors[0].q.size(); ++b) {
            if (sectors[0].q[b] > qs) continue;
            // Compare after removing the power law at each bin's own mean q.
            const double r0 = sectors[0].psd[b] / gen.psd().value(sectors[0].q[b]);
            const double rs = sectors[s].psd[b] / gen.psd().value(sectors[s].q[b]);
            EXPECT_NEAR(rs, r0, 0.02) << "sector " << s << " bin " << b;
        }
    }
    // Power above q_s per sector.
    for (int s = 0; s < 4; ++s) {
        SpectrumWindow w;
        w.qMin = qs * (1.0 + 1e-9);
        w.angleMin = s * kPi / 4.0;
        w.angleMax = (s + 1) * kPi / 4.0;
        const RadialPsd above = spec.radial(5, w);
        for (double c : above.psd) EXPECT_LT(c, 1e-20 * gen.psd().plateau()) << "sector " << s;
    }
}

// Parseval bookkeeping on a unit sine: h = a sin(2 pi m x / L) has variance a^2 / 2 and all
// its power in the two modes +-m: C = A a^2 / 4 each.
TEST(PowerSpectrum, ParsevalOnSine) {
    const int n = 64;
    const double size = 10e-6;
    const double a = 1e-7;
    const int m = 5;
    HeightMap h(n, size);
    for (int iy = 0; iy < n; ++iy) {
        for (int ix = 0; ix < n; ++ix) h.at(ix, iy) = a * std::sin(2.0 * kPi * m * ix / n);
    }
    const PowerSpectrum spec(h);
    EXPECT_LT(relErr(spec.variance(), a * a / 2.0), 1e-12);
    EXPECT_LT(relErr(spec.at(m, 0), size * size * a * a / 4.0), 1e-12);
    EXPECT_LT(spec.at(m + 1, 0), 1e-24 * spec.at(m, 0));
    // Slope of a sine: <(dh/dx)^2> = a^2 k^2 / 2 exactly in the spectral sum.
    const double k = 2.0 * kPi * m / size;
    EXPECT_LT(relErr(spec.meanSquareSlope(), a * a * k * k / 2.0), 1e-12);
}

// The discrete Parseval sum differs from the continuum closed form because only a few lattice
// modes sit on the plateau (pitfall 5). Measured: the closed form is 2.0 % low at the paper's
// L = 50 um (any grid), 0.02 % low at L = 500 um; the slope agrees to 0.1 % and 1e-6.
TEST(SelfAffinePsd, ClosedFormRmsMatchesDiscreteSum) {
    {
        const SelfAffinePsd psd(paperParams(512));
        const double qL = 2.0 * kPi / 50e-6;
        const double ratio = psd.continuumVariance(qL) / psd.discreteVariance();
        RecordProperty("paper_box_ratio", std::to_string(ratio));
        EXPECT_NEAR(ratio, 1.0, 0.025);
        EXPECT_LT(ratio, 0.99);  // the lattice effect is real at this box size
    }
    {
        PsdParameters p = paperParams(2048);
        p.size = 500e-6;
        p.shortCutoff = 8.73e6;  // the paper's q_s
        const SelfAffinePsd psd(p);
        const double qL = 2.0 * kPi / p.size;
        const double ratio = psd.continuumVariance(qL) / psd.discreteVariance();
        EXPECT_NEAR(ratio, 1.0, 1e-3);
        const double slopeRatio = psd.continuumMeanSquareSlope(qL) / psd.discreteMeanSquareSlope();
        EXPECT_NEAR(slopeRatio, 1.0, 1e-4);
    }
}

// RMS slope: the real-space forward-difference stencil equals its spectral counterpart to
// round-off, and approaches the continuum q^2 sum when q_s is well below the Nyquist.
TEST(Statistics, RmsSlopeRealVersusSpectral) {
    PsdParameters p = paperParams(512);
    p.shortCutoff = 0.1 * p.nyquist();
    const SurfaceGenerator gen(p);
    const HeightMap h = gen.generate(2);
    const RoughnessMeasures r = roughness(h);
    const PowerSpectrum spec(h);
    EXPECT_LT(relErr(r.rmsSlope * r.rmsSlope, spec.meanSquareSlopeStencil()), 1e-10);
    EXPECT_LT(relErr(r.rmsLaplacian * r.rmsLaplacian, spec.meanSquareLaplacianStencil()), 1e-9);
    EXPECT_LT(relErr(spec.meanSquareSlope(), gen.psd().discreteMeanSquareSlope()), 1e-10);
    EXPECT_LT(relErr(r.rmsSlope, std::sqrt(spec.meanSquareSlope())), 1e-3);
    EXPECT_LT(relErr(r.rms, 621e-9), 1e-10);
}

// Gaussian BAC: averaged over many seeds P(h > sigma) = 0.5 erfc(1 / sqrt 2) = 0.1587.
TEST(Statistics, BearingAreaIsGaussianOverSeeds) {
    PsdParameters p = paperParams(64);
    const SurfaceGenerator gen(p);
    const int seeds = 200;
    double above = 0.0, aboveCut = 0.0;
    for (int s = 0; s < seeds; ++s) {
        const HeightMap h = gen.generate(static_cast<std::uint64_t>(1000 + s));
        above += fractionAbove(h, p.rmsHeight);
        aboveCut += levelWithFractionAbove(h, 0.2) / p.rmsHeight;
    }
    EXPECT_NEAR(above / seeds, 0.5 * std::erfc(1.0 / std::sqrt(2.0)), 0.01);
    EXPECT_NEAR(aboveCut / seeds, 0.8416, 0.03);  // upper-20 % cut of a Gaussian
}

TEST(Statistics, BearingAreaCurveIsMonotone) {
    const HeightMap h = SurfaceGenerator(paperParams(64)).generate(4);
    const BearingAreaCurve bac = bearingAreaCurve(h, 51);
    ASSERT_EQ(bac.z.size(), 51u);
    EXPECT_LT(bac.fractionAbove.front(), 1.0);
    EXPECT_GT(bac.fractionAbove.front(), 0.999);
    EXPECT_EQ(bac.fractionAbove.back(), 0.0);
    for (std::size_t i = 1; i < bac.z.size(); ++i) {
        EXPECT_LE(bac.fractionAbove[i], bac.fractionAbove[i - 1]);
    }
    for (std::size_t i = 0; i < bac.z.size(); ++i) {
        EXPECT_EQ(bac.fractionAbove[i], fractionAbove(h, bac.z[i])) << i;  // brute-force count
    }
}

TEST(Statistics, UpperProfileKeepsTwentyPercentCaps) {
    const HeightMap h = SurfaceGenerator(paperParams(128)).generate(8);
    double zc = 0.0;
    const HeightMap u = upperProfile(h, 0.2, &zc);
    const double positive = fractionAbove(u, 0.0);
    EXPECT_NEAR(positive, 0.2, 1.0 / (128.0 * 128.0) + 1e-12);
    for (std::size_t i = 0; i < h.heights().size(); ++i) {
        EXPECT_DOUBLE_EQ(u.heights()[i], std::max(h.heights()[i] - zc, 0.0));
    }
}

TEST(Statistics, CropStatisticsOfWholeMapMatchField) {
    const HeightMap h = SurfaceGenerator(paperParams(64)).generate(6);
    // A radius covering the whole periodic square reproduces the field's statistics.
    const CropStatistics all = cropStatistics(h, 25e-6, 25e-6, 40e-6);
    EXPECT_EQ(all.samples, 64.0 * 64.0);
    EXPECT_LT(relErr(all.rmsAboutDatum, 621e-9), 1e-10);
    const CropStatistics disk = cropStatistics(h, 25e-6, 25e-6, 25e-6);
    EXPECT_NEAR(disk.samples / (64.0 * 64.0), kPi / 4.0, 0.01);
    HeightMap m = h;
    matchCropRms(m, 25e-6, 25e-6, 25e-6, 500e-9);
    const CropStatistics matched = cropStatistics(m, 25e-6, 25e-6, 25e-6);
    EXPECT_LT(relErr(matched.rms, 500e-9), 1e-12);
    EXPECT_NEAR(matched.mean, 0.0, 1e-12 * 500e-9);
}

TEST(HeightMap, BilinearInterpolationIsPeriodicAndExactAtSamples) {
    const HeightMap h = SurfaceGenerator(paperParams(16)).generate(3);
    const double l = h.spacing();
    EXPECT_DOUBLE_EQ(h.heightAt(3 * l, 5 * l), h.at(3, 5));
    EXPECT_NEAR(h.heightAt(3 * l + h.size(), 5 * l - 2 * h.size()), h.at(3, 5), 1e-20);
    EXPECT_NEAR(h.heightAt(15.5 * l, 0.0), 0.5 * (h.at(15, 0) + h.at(0, 0)), 1e-20);
    EXPECT_NEAR(
        h.heightAt(-0.25 * l, 2.5 * l),
        0.5 * (0.25 * (h.at(14, 2) + h.at(14, 3)) + 0.75 * (h.at(15, 2) + h.at(15, 3))) * 0 +
            0.5 * (0.25 * h.at(15, 2) + 0.75 * h.at(0, 2)) +
            0.5 * (0.25 * h.at(15, 3) + 0.75 * h.at(0, 3)),
        1e-20);
}

}  // namespace
}  // namespace agedem::surface
