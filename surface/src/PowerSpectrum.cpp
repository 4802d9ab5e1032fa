#include <agedem/surface/PowerSpectrum.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "FftwPlan2d.hpp"
#include "GridWaves.hpp"

namespace agedem::surface {

PowerSpectrum::PowerSpectrum(const HeightMap& map) : m_n(map.n()), m_size(map.size()) {
    detail::FftwPlan2d& plan = detail::FftwPlan2d::forSize(m_n);
    std::copy(map.heights().begin(), map.heights().end(), plan.real());
    plan.forward();
    // Eq. 4: h~ = l^2 X with X the unnormalised DFT; Eq. 5: C = |h~|^2 / A.
    const double l = map.spacing();
    const double factor = l * l * l * l / (m_size * m_size);
    const std::complex<double>* spec = plan.spectrum();
    m_psd.resize(plan.complexSize());
    for (std::size_t i = 0; i < m_psd.size(); ++i) m_psd[i] = factor * std::norm(spec[i]);
}

double PowerSpectrum::at(int kx, int ky) const {
    return m_psd[static_cast<std::size_t>(ky) * static_cast<std::size_t>(m_n / 2 + 1) +
                 static_cast<std::size_t>(kx)];
}

double PowerSpectrum::qx(int kx) const {
    return detail::waveStep(m_size) * kx;
}

double PowerSpectrum::qy(int ky) const {
    return detail::waveStep(m_size) * detail::signedIndex(ky, m_n);
}

template <typename Fn>
void PowerSpectrum::forEachMode(const SpectrumWindow& window, Fn fn) const {
    const double qLo = window.qMin > 0.0 ? window.qMin : 0.0;
    const double qHi = window.qMax > 0.0 ? window.qMax : HUGE_VAL;
    const bool sector = window.angleMax > window.angleMin;
    const int nh = m_n / 2 + 1;
    for (int ky = 0; ky < m_n; ++ky) {
        const double wy = qy(ky);
        for (int kx = 0; kx < nh; ++kx) {
            if (kx == 0 && ky == 0) continue;
            const double wx = qx(kx);
            const double q = std::hypot(wx, wy);
            if (q < qLo || q > qHi) continue;
            if (sector) {
                double theta = std::atan2(wy, wx);  // in (-pi/2, pi/2] since kx >= 0
                if (theta < 0.0) theta += std::numbers::pi;
                if (theta < window.angleMin || theta >= window.angleMax) continue;
            }
            // Interior columns stand for two modes (k and -k) with equal C.
            fn(wx, wy, q, at(kx, ky), detail::modeWeight(kx, m_n));
        }
    }
}

double PowerSpectrum::variance() const {
    double sum = 0.0;
    forEachMode({}, [&](double, double, double, double c, double w) { sum += w * c; });
    return sum / (m_size * m_size);
}

double PowerSpectrum::meanSquareSlope() const {
    double sum = 0.0;
    forEachMode({}, [&](double, double, double q, double c, double w) { sum += w * q * q * c; });
    return sum / (m_size * m_size);
}

namespace {
/// |D(q)|^2 of the forward difference (and minus the 5-point Laplacian symbol), 1/m^2.
double stencilSymbol(double wx, double wy, double l) {
    const double sx = std::sin(0.5 * wx * l);
    const double sy = std::sin(0.5 * wy * l);
    return 4.0 / (l * l) * (sx * sx + sy * sy);
}
}  // namespace

double PowerSpectrum::meanSquareSlopeStencil() const {
    const double l = m_size / m_n;
    double sum = 0.0;
    forEachMode({}, [&](double wx, double wy, double, double c, double w) {
        sum += w * stencilSymbol(wx, wy, l) * c;
    });
    return sum / (m_size * m_size);
}

double PowerSpectrum::meanSquareLaplacian() const {
    double sum = 0.0;
    forEachMode(
        {}, [&](double, double, double q, double c, double w) { sum += w * q * q * q * q * c; });
    return sum / (m_size * m_size);
}

double PowerSpectrum::meanSquareLaplacianStencil() const {
    const double l = m_size / m_n;
    double sum = 0.0;
    forEachMode({}, [&](double wx, double wy, double, double c, double w) {
        const double d = stencilSymbol(wx, wy, l);
        sum += w * d * d * c;
    });
    return sum / (m_size * m_size);
}

RadialPsd PowerSpectrum::radial(int bins, const SpectrumWindow& window) const {
    if (bins < 1) throw std::invalid_argument("surface.psd_bins: must be >= 1");
    const double l = m_size / m_n;
    const double qLo = window.qMin > 0.0 ? window.qMin : detail::waveStep(m_size);
    const double qHi = window.qMax > 0.0 ? window.qMax : std::numbers::sqrt2 * std::numbers::pi / l;
    const double logLo = std::log(qLo);
    // Widen the top edge a hair so the largest mode lands in the last bin.
    const double logSpan = std::log(qHi) * (1.0 + 1e-12) - logLo;
    std::vector<double> sumQ(static_cast<std::size_t>(bins), 0.0);
    std::vector<double> sumC(static_cast<std::size_t>(bins), 0.0);
    std::vector<double> count(static_cast<std::size_t>(bins), 0.0);
    SpectrumWindow w = window;
    w.qMin = qLo;
    w.qMax = qHi * (1.0 + 1e-12);
    forEachMode(w, [&](double, double, double q, double c, double weight) {
        int b = static_cast<int>((std::log(q) - logLo) / logSpan * bins);
        b = std::clamp(b, 0, bins - 1);
        const auto bb = static_cast<std::size_t>(b);
        sumQ[bb] += weight * q;
        sumC[bb] += weight * c;
        count[bb] += weight;
    });
    RadialPsd out;
    for (std::size_t b = 0; b < count.size(); ++b) {
        if (count[b] == 0.0) continue;
        out.q.push_back(sumQ[b] / count[b]);
        out.psd.push_back(sumC[b] / count[b]);
        out.modes.push_back(count[b]);
    }
    return out;
}

PsdFit PowerSpectrum::fit(const SpectrumWindow& window) const {
    // Weighted least squares of y = ln C against x = ln q (modes with C > 0 only).
    double sw = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
    forEachMode(window, [&](double, double, double q, double c, double w) {
        if (!(c > 0.0)) return;
        const double x = std::log(q);
        const double y = std::log(c);
        sw += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    });
    const double denom = sw * sxx - sx * sx;
    if (sw < 2.0 || !(denom > 1e-12 * sw * sxx)) {
        throw std::invalid_argument(
            "surface.fit_window: fewer than two distinct wavevectors with power in the window");
    }
    const double slope = (sw * sxy - sx * sy) / denom;  // = -2 - 2H
    PsdFit out;
    out.hurst = -0.5 * slope - 1.0;
    double sumC = 0.0, sumShape = 0.0;
    forEachMode(window, [&](double, double, double q, double c, double w) {
        if (!(c > 0.0)) return;
        sumC += w * c;
        sumShape += w * std::pow(q, slope);
    });
    out.c0 = sumC / sumShape;
    out.modes = sw;
    return out;
}

}  // namespace agedem::surface
