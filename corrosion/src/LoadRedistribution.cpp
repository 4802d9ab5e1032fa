#include <agedem/corrosion/LoadRedistribution.hpp>

#include <algorithm>
#include <cmath>

namespace agedem::corrosion {

namespace {

/// w (1 - (d/dEq)^2), with a failed bond (d <= 0) having shed all of w.
double shed(double w, double d, double dEq) {
    if (!(d > 0.0)) return w;
    const double s = std::min(1.0, (d / dEq) * (d / dEq));
    return w * (1.0 - s);
}

}  // namespace

void LearnedRedistribution::resize(std::size_t n) {
    frozen.resize(n);
    diameter.resize(n, 0.0);
    shedWeight.resize(n, 0.0);
    rhoSigma.resize(n, 0.0);
    rhoTau.resize(n, 0.0);
}

void LearnedRedistribution::indexContributors() {
    m_contributors.clear();
    for (std::size_t j = 0; j < shedWeight.size(); ++j)
        if (shedWeight[j] > 0.0 && diameter[j] > 0.0) m_contributors.push_back(j);
    m_shed = 0.0;
}

double LearnedRedistribution::shedLoad(std::span<const double> d) const {
    double sum = 0.0;
    for (const std::size_t j : m_contributors) sum += shed(shedWeight[j], d[j], diameter[j]);
    return sum;
}

void LearnedRedistribution::prepare(std::span<const double> d) const {
    m_shed = shedLoad(d);
}

engine::pbond::Stress LearnedRedistribution::stress(std::size_t i, double d) const {
    engine::pbond::Stress s = frozen.stress(i, d);
    s.sigma += rhoSigma[i] * m_shed;
    s.tau = std::max(0.0, s.tau + rhoTau[i] * m_shed);
    return s;
}

void RedistributionLearner::startWindow(const FrozenDeformation& frozen, std::span<const double> d,
                                        std::span<const double> shedWeight, double platen) {
    m_frozen = frozen;
    m_platen = platen;
    m_d.assign(d.begin(), d.end());
    m_weight.assign(shedWeight.begin(), shedWeight.end());
}

bool RedistributionLearner::learn(std::span<const engine::pbond::Stress> actual,
                                  std::span<const double> d, std::span<const std::uint8_t> intact,
                                  double platen, bool brokenInWindow,
                                  LearnedRedistribution& model) {
    const std::size_t n = m_d.size();
    if (brokenInWindow) {
        std::fill(model.rhoSigma.begin(), model.rhoSigma.end(), 0.0);
        std::fill(model.rhoTau.begin(), model.rhoTau.end(), 0.0);
        model.rhoPlaten = 0.0;
        m_prevSecantSigma.clear();
        m_prevSecantTau.clear();
        return true;
    }
    double lambda = 0.0;
    for (std::size_t j = 0; j < n; ++j)
        if (m_weight[j] > 0.0 && m_d[j] > 0.0)
            lambda += shed(m_weight[j], intact[j] ? d[j] : 0.0, m_d[j]);
    if (!(lambda > 0.0) || lambda < minWindowFraction * m_lastShed) return false;
    if (m_prevSecantSigma.size() != n) {
        m_prevSecantSigma.assign(n, 0.0);
        m_prevSecantTau.assign(n, 0.0);
    }
    // A bond losing its own section takes load faster and faster ((1 + c)/(s + c) in its area
    // fraction s, for surroundings c times as stiff as the bond): a secant that grew since the
    // last window is extrapolated, rho = r (1 + g (r/r_prev - 1)) capped at maxTrend r, so the
    // next window is not systematically late.
    const auto trend = [this](double now, double before) {
        if (!(now > 0.0 && before > 0.0 && now > before)) return now;
        return now * std::min(maxTrend, 1.0 + trendGain * (now / before - 1.0));
    };
    for (std::size_t i = 0; i < n; ++i) {
        double rs = 0.0, rt = 0.0;
        if (intact[i] && m_d[i] > 0.0) {
            const engine::pbond::Stress predicted = m_frozen.stress(i, d[i]);
            rs = (actual[i].sigma - predicted.sigma) / lambda;
            rt = (actual[i].tau - predicted.tau) / lambda;
        }
        model.rhoSigma[i] = trend(rs, m_prevSecantSigma[i]);
        model.rhoTau[i] = trend(rt, m_prevSecantTau[i]);
        m_prevSecantSigma[i] = rs;
        m_prevSecantTau[i] = rt;
    }
    model.rhoPlaten = (platen - m_platen) / lambda;
    m_lastShed = lambda;
    return true;
}

}  // namespace agedem::corrosion
