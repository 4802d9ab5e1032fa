#pragma once
// Shared by the calibration tests (CalibrationTest.cpp, validation/CalibrationValidationTest.cpp):
// agedem's own curves of the tiny block (tests/data/sweep-block.toml) as "measured" data.
#include <agedem/engine/Random.hpp>
#include <agedem/scene/Calibration.hpp>
#include <agedem/scene/Overrides.hpp>
#include <agedem/scene/ScenarioRunner.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

namespace agedem::test {

using namespace agedem::scene;
using agedem::corrosion::ConvergenceSample;
namespace fs = std::filesystem;

inline const fs::path kData = AGEDEM_SHARED_TEST_DATA_DIR;

constexpr double kBeta1True = 2e-10;  // m/s
constexpr double kBeta2True = 20.0;

/// The tiny block's curve at (beta1, beta2) and seed, sampled at 8 log-spaced times 10..1000 s.
inline Curve generated(double beta1, double beta2, std::int64_t seed) {
    const ScenarioSpec spec = sceneWithOverrides(
        readSceneSource(kData / "sweep-block.toml"),
        {{"seed", seed}, {"corrosion.beta1", beta1}, {"corrosion.beta2", beta2}}, "test");
    const RunResult run = runScene(spec);
    EXPECT_TRUE(run.clock.completed) << run.clock.message;
    Curve c;
    for (const ConvergenceSample& s : run.clock.samples) {
        if (s.time <= 0.0) continue;
        c.time.push_back(s.time);
        c.convergence.push_back(s.convergence);
    }
    return c;
}

/// Gaussian noise of `fraction` x max |c| (a fixed generator: deterministic).
inline Curve noisy(Curve c, double fraction) {
    double peak = 0.0;
    for (double v : c.convergence) peak = std::max(peak, std::abs(v));
    agedem::engine::PortableRng rng(2024);
    for (double& v : c.convergence) v += fraction * peak * rng.normal();
    return c;
}

inline std::string list(const std::vector<double>& v) {
    std::ostringstream os;
    os.precision(17);
    os << "[";
    for (std::size_t k = 0; k < v.size(); ++k) os << (k ? ", " : "") << v[k];
    return os.str() + "]";
}

inline CalibrationSpec spec(const Curve& measured, const std::string& extra) {
    const std::string text = "schema_version = 1\nscene = \"sweep-block.toml\"\n" + extra +
                             "\n[measured]\ntime_s = " + list(measured.time) +
                             "\nconvergence_m = " + list(measured.convergence) + "\n";
    return parseCalibrationText(text, kData / "calibration-test.toml");
}

inline const char* kBeta1Bounds = "[beta1]\nmin = 5e-11\nmax = 1e-9\n";
inline const char* kBeta2Parameter =
    "[[parameter]]\nkey = \"corrosion.beta2\"\nmin = 14.0\nmax = 26.0\nstart = 17.0\n"
    "[optimizer]\nmax_evaluations = 12\n";

}  // namespace agedem::test
