#include <agedem/surface/SelfAffinePsd.hpp>

#include <cmath>
#include <numbers>

#include "GridWaves.hpp"

namespace agedem::surface {

namespace {

/// Sum over every full-spectrum grid mode q != 0 of weight(q) * shape(q). Loops over the
/// quadrant kx, ky >= 0 of signed indices and multiplies by the number of sign images, which
/// quarters the pow() calls compared with a full-grid loop.
template <typename Weight>
double gridSum(const SelfAffinePsd& psd, const PsdParameters& p, Weight weight) {
    const int n = p.grid;
    const double dq = detail::waveStep(p.size);
    const int kMax = n / 2;  // largest |signed index|
    double total = 0.0;
    for (int ky = 0; ky <= kMax; ++ky) {
        // Bins with signed index +ky and -ky are distinct unless ky == 0 or ky is the even-n
        // Nyquist index (which has only one bin, n/2).
        const double imagesY = (ky == 0 || (n % 2 == 0 && 2 * ky == n)) ? 1.0 : 2.0;
        for (int kx = 0; kx <= kMax; ++kx) {
            if (kx == 0 && ky == 0) continue;
            const double imagesX = (kx == 0 || (n % 2 == 0 && 2 * kx == n)) ? 1.0 : 2.0;
            const double q = dq * std::hypot(static_cast<double>(kx), static_cast<double>(ky));
            if (!psd.retains(q)) continue;
            total += imagesX * imagesY * weight(q) * psd.shape(q);
        }
    }
    return total;
}

}  // namespace

SelfAffinePsd::SelfAffinePsd(const PsdParameters& params) : m_params(params) {
    m_params.validate();
    m_qs = m_params.effectiveShortCutoff();
    // Paper Eq. 7 with C = C0 f(q): rms^2 = (C0 / A) sum_q f(q)  =>  C0 = rms^2 A / sum f.
    const double area = m_params.size * m_params.size;
    const double sumShape = gridSum(*this, m_params, [](double) { return 1.0; });
    m_c0 = m_params.rmsHeight * m_params.rmsHeight * area / sumShape;

    const int n = m_params.grid;
    const double dq = detail::waveStep(m_params.size);
    for (int ky = 0; ky <= n / 2; ++ky) {
        for (int kx = 0; kx <= n / 2; ++kx) {
            const double q = dq * std::hypot(static_cast<double>(kx), static_cast<double>(ky));
            if (q > m_realisedQs && retains(q)) m_realisedQs = q;
        }
    }
}

double SelfAffinePsd::plateau() const {
    return m_c0 * std::pow(m_params.rollOff, -2.0 - 2.0 * m_params.hurst);
}

bool SelfAffinePsd::retains(double q) const {
    return q > 0.0 && q <= m_qs * (1.0 + 1e-12);
}

double SelfAffinePsd::shape(double q) const {
    if (!retains(q)) return 0.0;
    const double qq = q < m_params.rollOff ? m_params.rollOff : q;  // roll-off plateau
    return std::pow(qq, -2.0 - 2.0 * m_params.hurst);
}

double SelfAffinePsd::value(double q) const {
    return m_c0 * shape(q);
}

double SelfAffinePsd::discreteVariance() const {
    const double area = m_params.size * m_params.size;
    return m_c0 / area * gridSum(*this, m_params, [](double) { return 1.0; });
}

double SelfAffinePsd::discreteMeanSquareSlope() const {
    const double area = m_params.size * m_params.size;
    return m_c0 / area * gridSum(*this, m_params, [](double q) { return q * q; });
}

double SelfAffinePsd::continuumVariance(double qL) const {
    const double h = m_params.hurst;
    const double qr = m_params.rollOff;
    // (1/A) sum_q -> (1 / 4 pi^2) int d^2q = (1 / 2 pi) int q dq.
    return plateau() * qr * qr / (4.0 * std::numbers::pi) *
           (1.0 - (qL / qr) * (qL / qr) + (1.0 - std::pow(m_qs / qr, -2.0 * h)) / h);
}

double SelfAffinePsd::continuumMeanSquareSlope(double qL) const {
    const double h = m_params.hurst;
    const double qr = m_params.rollOff;
    const double plateauPart =
        plateau() / (2.0 * std::numbers::pi) * (std::pow(qr, 4) - std::pow(qL, 4)) / 4.0;
    // H = 1 is the logarithmic limit of (q_s^(2-2H) - q_r^(2-2H)) / (2 - 2H).
    const double tail = (h == 1.0) ? std::log(m_qs / qr)
                                   : (std::pow(m_qs, 2.0 - 2.0 * h) - std::pow(qr, 2.0 - 2.0 * h)) /
                                         (2.0 - 2.0 * h);
    return plateauPart + m_c0 / (2.0 * std::numbers::pi) * tail;
}

}  // namespace agedem::surface
