// Times surface generation and analysis for 512^2, 2048^2 and 4096^2 grids.
// Run: agedem_surface_bench [repetitions=5]. Prints the median in ms and the ratio vs 512^2.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <agedem/surface/PowerSpectrum.hpp>
#include <agedem/surface/Statistics.hpp>
#include <agedem/surface/SurfaceGenerator.hpp>

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

double ms(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

int main(int argc, char** argv) {
    using namespace agedem::surface;
    const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
    std::printf("%6s %12s %12s %12s %12s %10s\n", "grid", "setup_ms", "generate_ms", "analyse_ms",
                "total_ms", "x_512");
    double base = 0.0;
    double sink = 0.0;
    for (int n : {512, 2048, 4096}) {
        PsdParameters p;  // paper values: H 0.8, q_r 0.5 /um, 621 nm, 50 um
        p.grid = n;
        std::vector<double> setup, gen, ana, total;
        // One untimed warm-up builds the cached FFTW plans for this size.
        {
            const SurfaceGenerator g(p);
            const PowerSpectrum s(g.generate(0));
            sink += s.variance();
        }
        for (int r = 0; r < reps; ++r) {
            const auto t0 = Clock::now();
            const SurfaceGenerator g(p);  // C0 Parseval sum + amplitude table
            const auto t1 = Clock::now();
            const HeightMap h = g.generate(static_cast<std::uint64_t>(r + 1));
            const auto t2 = Clock::now();
            // Analysis: spectrum, radial PSD, fit, real-space measures, BAC, upper-20 % PSD.
            const PowerSpectrum s(h);
            const RadialPsd rad = s.radial(40);
            SpectrumWindow w;
            w.qMin = 1.5 * p.rollOff;
            w.qMax = 0.7 * g.psd().shortCutoff();
            const PsdFit fit = s.fit(w);
            const RoughnessMeasures m = roughness(h);
            const BearingAreaCurve bac = bearingAreaCurve(h, 201);
            const RadialPsd up = PowerSpectrum(upperProfile(h, 0.2)).radial(40);
            const auto t3 = Clock::now();
            sink += fit.hurst + m.rmsSlope + bac.fractionAbove[1] + rad.psd[0] + up.psd[0];
            setup.push_back(ms(t0, t1));
            gen.push_back(ms(t1, t2));
            ana.push_back(ms(t2, t3));
            total.push_back(ms(t0, t3));
        }
        const double t = median(total);
        if (n == 512) base = t;
        std::printf("%6d %12.1f %12.1f %12.1f %12.1f %10.1f\n", n, median(setup), median(gen),
                    median(ana), t, t / base);
    }
    std::printf(
        "(checksum %g; median of %d repetitions; N log N ideal ratio 2048: %.1f, 4096: %.1f)\n",
        sink, reps, 16.0 * 11.0 / 9.0, 64.0 * 12.0 / 9.0);
    return 0;
}
