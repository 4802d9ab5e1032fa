// Calibration (docs/calibration.md): beta1 by the time shift of one run is recovered from curves
// agedem itself generated, with and without noise; the spread over seeds is reported; bad
// calibration files are one-line errors. beta1 and beta2 together (NLopt, a dozen runs) are in
// validation/CalibrationValidationTest.cpp.
#include "CalibrationFixtures.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace agedem::test;

namespace {

std::string errorOf(const std::string& text) {
    try {
        parseCalibrationText(text, kData / "calibration-test.toml");
    } catch (const ScenarioError& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace

TEST(Calibration, TheTimeShiftRecoversBeta1ExactlyOnACurveLinearInLogTime) {
    // c_ref(u) = a log(u / u0) is linear in log time, so the log-time interpolation is exact and
    // c(t; beta1) = c_ref(t beta1 / beta1_ref) is recovered to the golden-section tolerance.
    const double a = 1e-9, u0 = 1.0, ref = 1e-10;
    std::vector<ConvergenceSample> samples(1);
    for (int k = 0; k <= 40; ++k) {
        ConvergenceSample s;
        s.time = 10.0 * std::pow(10.0, k / 10.0);
        s.convergence = a * std::log(s.time / u0);
        samples.push_back(s);
    }
    Curve m;
    for (double t : {100.0, 300.0, 1000.0, 3000.0}) {
        m.time.push_back(t);
        m.convergence.push_back(a * std::log(t * (3.7e-10 / ref) / u0));
    }
    CalibrationSpec s;
    s.measured = m;
    s.beta1Fitted = true;
    s.beta1Min = 1e-11;
    s.beta1Max = 1e-8;
    s.beta1Reference = ref;
    const Beta1Fit f = fitBeta1(samples, s);
    EXPECT_NEAR(f.beta1 / 3.7e-10, 1.0, 1e-7);
    EXPECT_LT(f.objective, 1e-7);
    EXPECT_DOUBLE_EQ(interpolateCurve(samples, 0.0), 0.0);
    EXPECT_DOUBLE_EQ(interpolateCurve(samples, 5.0), 0.5 * samples[1].convergence);
}

TEST(Calibration, RecoversBeta1FromOneRunOfAgedemsOwnCurve) {
    const CalibrationSpec s = spec(generated(kBeta1True, kBeta2True, 3), kBeta1Bounds);
    const SeedFit f = fitSeed(s, 3, 1);
    ASSERT_EQ(f.evaluations.size(), 1u);  // no run per trial beta1
    std::printf("beta1 only, no noise: beta1 = %.6g (true %.6g), objective %.3g\n", f.beta1,
                kBeta1True, f.objective);
    EXPECT_NEAR(std::log(f.beta1 / kBeta1True), 0.0, 0.02);
    EXPECT_LT(f.objective, 0.01);
    ASSERT_EQ(f.targets.size(), 1u);
    ASSERT_EQ(f.targets[0].residuals.size(), s.measured.time.size());
}

TEST(Calibration, AStoppedTrialFitsTheSameBeta1AsTheWholeRun) {
    // A beta1 range wide enough that the trial at the reference runs far past the measured
    // curve: with a stop at 2 x the largest measured value it ends there, without it
    // (stop_factor = 0) it runs the whole shift range. The fit must not see the difference.
    // The early half of the block's curve: the whole block creeps to a few times that before
    // it goes quiescent, so a trial does pass the stop.
    Curve measured = generated(kBeta1True, kBeta2True, 3);
    measured.time.resize(measured.time.size() / 2);
    measured.convergence.resize(measured.time.size());
    const std::string wide = "[beta1]\nmin = 5e-11\nmax = 2e-8\n";
    const CalibrationSpec stopped = spec(measured, std::string("stop_factor = 2\n") + wide);
    const CalibrationSpec whole = spec(measured, std::string("stop_factor = 0\n") + wide);
    double peak = 0.0;
    for (double c : measured.convergence) peak = std::max(peak, c);
    const ScenarioSpec trial = stopped.trialScene(3, {});
    EXPECT_DOUBLE_EQ(trial.clock.stopConvergence, 2.0 * peak);
    EXPECT_DOUBLE_EQ(spec(measured, wide).trialScene(3, {}).clock.stopConvergence, 3.0 * peak);
    EXPECT_EQ(whole.trialScene(3, {}).clock.stopConvergence, 0.0);

    const SeedFit a = fitSeed(stopped, 3, 1);
    const SeedFit b = fitSeed(whole, 3, 1);
    ASSERT_EQ(a.evaluations.size(), 1u);
    ASSERT_EQ(b.evaluations.size(), 1u);
    ASSERT_TRUE(a.evaluations[0].completed) << a.evaluations[0].message;
    EXPECT_NE(a.evaluations[0].message.find("passed the stop"), std::string::npos)
        << "the trial must actually stop for this test to test anything: "
        << a.evaluations[0].message;
    EXPECT_EQ(b.evaluations[0].message.find("passed the stop"), std::string::npos);
    std::printf("stopped trial %.3g s of wall, whole run %.3g s; beta1 %.9g and %.9g\n",
                a.evaluations[0].wallSeconds, b.evaluations[0].wallSeconds, a.beta1, b.beta1);
    EXPECT_EQ(a.beta1, b.beta1);
    EXPECT_EQ(a.objective, b.objective);
}

TEST(Calibration, EveryFinishedRunIsOnDiskBeforeTheFitEnds) {
    // A paper-scale fit runs for hours: each seed's evaluations so far are rewritten after
    // every run, so a killed calibration keeps what it finished.
    const fs::path out = fs::path(AGEDEM_BINARY_DIR) / "test-output" / "calibration-partial";
    fs::remove_all(out);
    const CalibrationSpec s = spec(generated(kBeta1True, kBeta2True, 3),
                                   "out = \"" + out.string() + "\"\n" + kBeta1Bounds);
    const SeedFit f = fitSeed(s, 3, 1);
    std::ifstream csv(out / "seed-3-evaluations.csv");
    ASSERT_TRUE(csv.good()) << "no per-seed evaluations file in " << out;
    std::string header, row;
    std::getline(csv, header);
    EXPECT_EQ(header.rfind("seed,evaluation,beta1_m_per_s,objective", 0), 0u) << header;
    std::size_t rows = 0;
    while (std::getline(csv, row)) rows += row.empty() ? 0 : 1;
    EXPECT_EQ(rows, f.evaluations.size());
}

TEST(Calibration, RecoversBeta1FromANoisyCurve) {
    const CalibrationSpec s = spec(noisy(generated(kBeta1True, kBeta2True, 3), 0.03), kBeta1Bounds);
    const SeedFit f = fitSeed(s, 3, 1);
    std::printf("beta1 only, 3 %% noise: beta1 = %.6g (true %.6g), objective %.3g\n", f.beta1,
                kBeta1True, f.objective);
    EXPECT_NEAR(std::log(f.beta1 / kBeta1True), 0.0, std::log(1.2));
    EXPECT_GT(f.objective, 0.005);  // the noise is in the residuals
}

TEST(Calibration, TheSpreadOverSeedsIsTheUncertainty) {
    const CalibrationSpec s =
        spec(generated(kBeta1True, kBeta2True, 3), std::string("seeds = [3, 4]\n") + kBeta1Bounds);
    std::vector<SeedFit> fits;
    for (std::uint64_t seed : {4u, 3u}) fits.push_back(fitSeed(s, seed, 1));
    const CalibrationResult r = summarizeCalibration(s, fits);
    ASSERT_EQ(r.fits.size(), 2u);
    EXPECT_EQ(r.fits[0].seed, 3u);  // spec order
    ASSERT_EQ(r.names, std::vector<std::string>{"corrosion.beta1"});
    EXPECT_TRUE(r.log10[0]);
    EXPECT_GT(r.spread[0], 0.0);  // other packings and strengths fit another beta1
    EXPECT_LT(r.spread[0], 1.0);  // ... within a decade
    double mean = 0.0;
    for (const SeedFit& f : r.fits) mean += std::log10(f.beta1) / 2.0;
    EXPECT_NEAR(r.mean[0], mean, 1e-12);
    std::printf("beta1 over seeds 3, 4: 10^(%.4f +- %.4f)\n", r.mean[0], r.spread[0]);
    // The record used to gather fits over MPI keeps everything.
    const SeedFit back = decodeSeedFit(encodeSeedFit(r.fits[1]));
    EXPECT_EQ(back.beta1, r.fits[1].beta1);
    ASSERT_EQ(back.targets.size(), 1u);
    EXPECT_EQ(back.targets[0].residuals, r.fits[1].targets[0].residuals);
    EXPECT_EQ(back.evaluations.size(), r.fits[1].evaluations.size());
}

/// method = "grid" runs every listed value once (with beta1 by the shift at each) and keeps the
/// best: on agedem's own curve at beta2 = 20, the grid point 20 wins (the others miss by more
/// than the interpolation error of the shift) and its beta1 is the true one.
TEST(Calibration, AGridRunsEveryValueAndKeepsTheTrueOne) {
    const CalibrationSpec s =
        spec(generated(kBeta1True, kBeta2True, 3),
             std::string(kBeta1Bounds) +
                 "[[parameter]]\nkey = \"corrosion.beta2\"\nmin = 10.0\nmax = 30.0\n"
                 "values = [30.0, 20.0, 12.0]\n[optimizer]\nmethod = \"grid\"\n");
    const SeedFit f = fitSeed(s, 3, 1);
    ASSERT_EQ(f.evaluations.size(), 3u);
    EXPECT_EQ(f.evaluations[0].values, std::vector<double>{30.0});
    EXPECT_EQ(f.evaluations[1].values, std::vector<double>{20.0});
    EXPECT_EQ(f.evaluations[2].values, std::vector<double>{12.0});
    ASSERT_EQ(f.values.size(), 1u);
    EXPECT_EQ(f.values[0], 20.0);
    // Same tolerances as RecoversBeta1FromOneRunOfAgedemsOwnCurve: the run at the reference
    // beta1 is sampled and interpolated on the shifted axis, so the fit is close, not exact.
    EXPECT_NEAR(std::log(f.beta1 / kBeta1True), 0.0, 0.02);
    EXPECT_LT(f.objective, 0.01);
    for (const auto& e : f.evaluations) {
        if (e.values[0] != 20.0) {
            EXPECT_GT(e.objective, f.objective);
        }
    }
    std::printf("grid over beta2 {30, 20, 12}: objectives %.3g %.3g %.3g\n",
                f.evaluations[0].objective, f.evaluations[1].objective, f.evaluations[2].objective);
}

/// Seeds of a grid may pick different points, and the mean of their picks is then no point of
/// the grid (no run stands behind it). The joint point is the one whose objective averaged over
/// the seeds is lowest among the points every seed completed, with each seed's beta1 there.
TEST(Calibration, AGridsJointPointIsTheBestOnAverageOverTheSeeds) {
    const CalibrationSpec s = parseCalibrationFile(kData / "calibration-grid-block.toml");
    ASSERT_EQ(s.seeds, (std::vector<std::uint64_t>{3, 4}));
    // beta2, beta1 (m/s), objective, completed: seed 3 is best at 20, seed 4 at 16; 20 would
    // also win on average if seed 4's run of it counted, but seed 4 did not complete it.
    struct Row {
        double beta2, beta1, objective;
        bool completed;
    };
    const auto fitOf = [](std::uint64_t seed, const std::vector<Row>& rows) {
        SeedFit f;
        f.seed = seed;
        f.objective = std::numeric_limits<double>::infinity();
        for (const Row& r : rows) {
            Evaluation e;
            e.seed = seed;
            e.index = static_cast<int>(f.evaluations.size());
            e.values = {r.beta2};
            e.beta1 = r.completed ? r.beta1 : std::numeric_limits<double>::quiet_NaN();
            e.objective = r.objective;
            e.completed = r.completed;
            f.evaluations.push_back(e);
            if (r.completed && r.objective < f.objective) {
                f.objective = r.objective;
                f.values = e.values;
                f.beta1 = r.beta1;
            }
        }
        return f;
    };
    const std::vector<SeedFit> fits = {
        fitOf(4, {{16.0, 1.5e-10, 0.01, true}, {20.0, 0, 1e30, false}, {24.0, 3e-10, 0.09, true}}),
        fitOf(3,
              {{16.0, 1e-10, 0.05, true}, {20.0, 2e-10, 1e-3, true}, {24.0, 4e-10, 0.04, true}})};
    const CalibrationResult r = summarizeCalibration(s, fits);
    EXPECT_DOUBLE_EQ(r.mean[0], 18.0);  // the per-seed picks 20 and 16: no grid point
    ASSERT_TRUE(r.gridJoint);
    EXPECT_EQ(r.gridJoint->values, std::vector<double>{16.0});
    EXPECT_DOUBLE_EQ(r.gridJoint->meanObjective, 0.03);                    // (0.05 + 0.01) / 2
    EXPECT_EQ(r.gridJoint->beta1, (std::vector<double>{1e-10, 1.5e-10}));  // spec seed order
    EXPECT_NEAR(r.gridJoint->beta1MeanLog10, 0.5 * (std::log10(1e-10) + std::log10(1.5e-10)),
                1e-12);
    EXPECT_NEAR(r.gridJoint->beta1SpreadLog10, std::log10(1.5) / std::sqrt(2.0), 1e-12);

    const fs::path dir =
        fs::temp_directory_path() / ("agedem-grid-joint-" + std::to_string(::getpid()));
    writeCalibrationOutputs(s, r, dir);
    std::ifstream in(dir / "calibration.json");
    std::ostringstream text;
    text << in.rdbuf();
    EXPECT_NE(text.str().find("\"grid_joint\""), std::string::npos) << text.str();
    fs::remove_all(dir);

    // Without a grid there is no joint point: the per-seed fits are the estimate.
    const CalibrationSpec beta1Only =
        spec(generated(kBeta1True, kBeta2True, 3), std::string("seeds = [3, 4]\n") + kBeta1Bounds);
    EXPECT_FALSE(summarizeCalibration(beta1Only, fits).gridJoint);
}

/// A beta1-only calibration scored part-way (docs/calibration.md, "Provisional fits"): a run at
/// the reference that has reached u scores exactly every beta1 up to beta1_ref u / t_max, so the
/// provisional fit over that range is the completed run's fit over the same range, to the bit;
/// cut short below the true beta1 it ends at the top of its range and says so; complete, it is
/// the calibration's own fit.
TEST(Calibration, AProvisionalFitScoresTheBeta1RangeThatARunPartWayAlreadyCovers) {
    const fs::path dir = fs::path(AGEDEM_BINARY_DIR) / "test-output" / "calibration-provisional";
    fs::remove_all(dir);
    const Curve measured = generated(kBeta1True, kBeta2True, 3);
    const double lastMeasured = measured.time.back();
    const CalibrationSpec s = spec(measured, "runs = \"" + (dir / "runs").string() +
                                                 "\"\ncheckpoint_interval = 1e-9\n" + kBeta1Bounds);
    const KeptRuns kept = s.keptRuns();
    const ScenarioSpec trial = s.trialScene(3, {});
    const std::string identity = s.trialSceneIdentity(3, {});

    // Nothing run: nothing covered, nothing scored.
    {
        const std::vector<ProvisionalFit> p = provisionalFits(s);
        ASSERT_EQ(p.size(), 1u);
        ASSERT_EQ(p[0].targets.size(), 1u);
        EXPECT_EQ(p[0].targets[0].reachedTime, 0.0);
        EXPECT_EQ(p[0].coveredBeta1, 0.0);
        EXPECT_FALSE(p[0].joint);
        EXPECT_FALSE(p[0].targets[0].alone);
    }
    // Kills the run at the first checkpoint whose samples reach past `reach` s of its clock.
    const auto killPast = [&](double reach) {
        RunHooks kill;
        kill.checkpointWritten = [reach](const fs::path& file) {
            const CheckpointStatus c = readCheckpointStatus(file.parent_path());
            if (!c.samples.empty() && c.samples.back().time > reach)
                throw std::runtime_error("killed");
        };
        EXPECT_THROW(kept.run(trial, identity, kill), std::runtime_error);
        ASSERT_EQ(kept.status(identity).state, KeptRunStatus::State::InProgress);
    };
    // The measured times map to t beta1 / beta1_ref on the run's clock: the true beta1 needs
    // the run up to trueReach.
    const double trueReach = lastMeasured * kBeta1True / s.beta1Reference;
    killPast(0.5 * trueReach);
    const std::vector<ProvisionalFit> early = provisionalFits(s);
    const ProvisionalTarget& e = early.at(0).targets.at(0);
    EXPECT_GT(e.reachedTime, 0.5 * trueReach);
    EXPECT_LT(e.reachedTime, trueReach) << "the kill must stop the run below the true beta1";
    EXPECT_DOUBLE_EQ(e.coveredBeta1, s.beta1Reference * e.reachedTime / lastMeasured);
    ASSERT_TRUE(e.alone) << "covered " << e.coveredBeta1 << " below the lower bound";
    // The curve still falls towards the true beta1 beyond the covered range.
    EXPECT_TRUE(e.aloneAtCoverageEdge) << e.alone->beta1 << " of " << e.coveredBeta1;
    // Point by point the earlier measured times are covered further, the last one as far as the
    // curve; within its range each point's closest beta1 misses it by no more than the curve's
    // own best does.
    ASSERT_EQ(e.points.size(), measured.time.size());
    EXPECT_DOUBLE_EQ(e.points.back().coveredBeta1, e.coveredBeta1);
    EXPECT_GT(e.points.front().coveredBeta1, e.coveredBeta1);
    for (std::size_t i = 0; i < e.points.size(); ++i) {
        const ProvisionalPoint& pt = e.points[i];
        ASSERT_TRUE(pt.closestBeta1) << i;
        EXPECT_LE(*pt.closestBeta1, pt.coveredBeta1 * (1.0 + 1e-12)) << i;
        const double atAlone = interpolateCurve(kept.status(identity).checkpoint->samples,
                                                pt.time * e.alone->beta1 / s.beta1Reference) -
                               pt.measured;
        EXPECT_LE(std::abs(pt.missAtClosest), std::abs(atAlone) * (1.0 + 1e-9) + 1e-18) << i;
    }
    ASSERT_TRUE(early[0].joint);
    EXPECT_TRUE(early[0].jointAtCoverageEdge);

    killPast(1.3 * trueReach);
    const std::vector<ProvisionalFit> late = provisionalFits(s);
    const ProvisionalTarget& l = late.at(0).targets.at(0);
    EXPECT_GT(l.coveredBeta1, 1.3 * kBeta1True);
    EXPECT_LT(l.coveredBeta1, s.beta1Max);
    ASSERT_TRUE(l.alone);
    EXPECT_FALSE(l.aloneAtCoverageEdge);
    // The same bounds as RecoversBeta1FromOneRunOfAgedemsOwnCurve: the run is the same one.
    EXPECT_NEAR(std::log(l.alone->beta1 / kBeta1True), 0.0, 0.02);
    ASSERT_TRUE(late[0].joint);
    EXPECT_EQ(late[0].joint->beta1, l.alone->beta1);  // one curve: the joint fit is its own
    // Read at an asked beta1 that the run part-way covers for every point, and at one that it
    // covers for the first measured point only (an earlier time reaches further).
    const double asked = 0.9 * l.coveredBeta1;
    const std::vector<ProvisionalFit> readLate = provisionalFits(s, asked);
    const double beyond = 1.05 * l.coveredBeta1;
    if (beyond < l.points.front().coveredBeta1 && beyond <= s.beta1Max) {
        const std::vector<ProvisionalFit> readBeyond = provisionalFits(s, beyond);
        EXPECT_TRUE(readBeyond.at(0).targets.at(0).points.front().modelAtAsked);
        EXPECT_FALSE(readBeyond.at(0).targets.at(0).points.back().modelAtAsked);
    } else {
        ADD_FAILURE() << "the late run leaves no beta1 covered by the first point only";
    }

    // Completed: the provisional fit over the late run's range is the completed run's fit over
    // that range, bit for bit (the samples so far are the first samples of the whole run) ...
    const KeptRun whole = kept.run(trial, identity);
    ASSERT_TRUE(whole.completed) << whole.message;
    CalibrationSpec cut = s;
    cut.beta1Max = l.coveredBeta1;
    const Beta1Fit sameRange = fitBeta1(whole.samples, cut);
    EXPECT_EQ(sameRange.beta1, l.alone->beta1);
    EXPECT_EQ(sameRange.objective, l.alone->objective);
    // ... and, with every beta1 covered, the calibration's own fit.
    const std::vector<ProvisionalFit> done = provisionalFits(s);
    EXPECT_EQ(done.at(0).coveredBeta1, s.beta1Max);
    const SeedFit f = fitSeed(s, 3, 1, {}, kept);
    ASSERT_TRUE(done[0].joint);
    EXPECT_EQ(done[0].joint->beta1, f.beta1);
    EXPECT_EQ(done[0].joint->objective, f.objective);
    EXPECT_FALSE(done[0].jointAtCoverageEdge);
    // Every point covered, and met closely somewhere in the bounds (the curve is agedem's own).
    double peak = 0.0;
    for (double c : measured.convergence) peak = std::max(peak, std::abs(c));
    for (const ProvisionalPoint& pt : done[0].targets.at(0).points) {
        EXPECT_EQ(pt.coveredBeta1, s.beta1Max);
        EXPECT_LT(std::abs(pt.missAtClosest), 0.01 * peak) << pt.time;
        // The model at the joint best is the fitted curve there, by the time shift.
        ASSERT_TRUE(pt.modelAtJoint) << pt.time;
        EXPECT_EQ(*pt.modelAtJoint,
                  interpolateCurve(whole.samples, pt.time * (f.beta1 / s.beta1Reference)));
        EXPECT_FALSE(pt.modelAtAsked) << "no beta1 asked";
        // The run's state there: the last sample at or before the reading time.
        const double u = pt.time * (f.beta1 / s.beta1Reference);
        const agedem::corrosion::ConvergenceSample* before = &whole.samples.front();
        for (const agedem::corrosion::ConvergenceSample& smp : whole.samples)
            if (smp.time <= u) before = &smp;
        ASSERT_TRUE(pt.contactsAtJoint && pt.failuresAtJoint) << pt.time;
        EXPECT_EQ(*pt.contactsAtJoint, before->platenContacts) << pt.time;
        EXPECT_EQ(*pt.failuresAtJoint, before->failures) << pt.time;
    }
    ASSERT_TRUE(done[0].targets[0].contactsAtStart);
    EXPECT_EQ(*done[0].targets[0].contactsAtStart, whole.samples.front().platenContacts);
    EXPECT_GT(*done[0].targets[0].points.back().failuresAtJoint, 0u) << "a run that corrodes";
    // Read at an asked beta1: where the run part-way covered it, the same value as the completed
    // run gives (its first samples are the whole run's); beyond its reach, nothing.
    const std::vector<ProvisionalFit> readDone = provisionalFits(s, asked);
    for (std::size_t i = 0; i < measured.time.size(); ++i) {
        const ProvisionalPoint& pt = readDone.at(0).targets.at(0).points.at(i);
        ASSERT_TRUE(pt.modelAtAsked) << i;
        EXPECT_EQ(*pt.modelAtAsked,
                  interpolateCurve(whole.samples, pt.time * (asked / s.beta1Reference)));
        ASSERT_TRUE(readLate.at(0).targets.at(0).points.at(i).modelAtAsked) << i;
        EXPECT_EQ(*readLate[0].targets[0].points[i].modelAtAsked, *pt.modelAtAsked) << i;
    }
    EXPECT_THROW(provisionalFits(s, 2.0 * s.beta1Max), ScenarioError) << "outside the bounds";
    EXPECT_THROW(provisionalFits(s, 0.5 * s.beta1Min), ScenarioError) << "outside the bounds";

    // An optimiser's runs are not planned: its calibration cannot be scored part-way.
    EXPECT_THROW(provisionalFits(spec(measured, std::string(kBeta1Bounds) + kBeta2Parameter)),
                 ScenarioError);
    fs::remove_all(dir);
}

TEST(Calibration, BadCalibrationFilesAreOneLineErrors) {
    const std::string head = "schema_version = 1\nscene = \"sweep-block.toml\"\n";
    const std::string measured =
        "[measured]\ntime_s = [10.0, 100.0]\nconvergence_m = [1e-12, 1e-11]\n";
    auto expectError = [&](const std::string& text, const std::string& part) {
        const std::string m = errorOf(text);
        EXPECT_NE(m.find(part), std::string::npos) << "got: " << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    };
    expectError(head + "[beta1]\nmin = 1e-11\nmax = 1e-9\n", "measured: missing table");
    expectError(
        head + kBeta1Bounds + "[measured]\ntime_s = [10.0, 100.0]\nconvergence_m = [1e-12]\n",
        "measured.convergence_m: must have as many values as time_s");
    expectError(head + kBeta1Bounds +
                    "[measured]\ntime_s = [100.0, 10.0]\nconvergence_m = [1e-12, 1e-11]\n",
                "measured.time_s: must be strictly increasing");
    expectError(head + measured, "nothing to fit");
    expectError(head + "checkpoint_interval = -1.0\n" + kBeta1Bounds + measured,
                "checkpoint_interval: must be >= 0 s");
    expectError(head + "keep_runs = \"yes\"\n" + kBeta1Bounds + measured, "keep_runs");
    expectError(head + "keep_run = true\n" + kBeta1Bounds + measured, "keep_run: unknown key");
    expectError(head + measured + "[beta1]\nmin = 1e-9\nmax = 1e-11\n", "beta1.max: must be >=");
    expectError(
        head + measured + "[[parameter]]\nkey = \"corrosion.beta1\"\nmin = 1e-11\nmax = 1e-9\n",
        "use a [beta1] table");
    expectError(
        head + measured + "[[parameter]]\nkey = \"corrosion.beta3\"\nmin = 1.0\nmax = 2.0\n",
        "corrosion.beta3: unknown key");
    expectError(
        head + measured + "[[parameter]]\nkey = \"corrosion.beta2\"\nmin = -1.0\nmax = 2.0\n",
        "corrosion.beta2: must be >= 0");
    expectError(head + measured +
                    "[[parameter]]\nkey = \"corrosion.beta2\"\nmin = 0.0\nmax = 2.0\nlog = true\n",
                "parameter[0].min: must be > 0 with log = true");
    expectError(head + measured + kBeta1Bounds + "[optimizer]\nmethod = \"annealing\"\n",
                "optimizer.method: must be one of");
    const std::string beta2 = "[[parameter]]\nkey = \"corrosion.beta2\"\nmin = 10.0\nmax = 30.0\n";
    expectError(head + measured + beta2 + "[optimizer]\nmethod = \"grid\"\n",
                "parameter[0].values: missing");
    expectError(head + measured + beta2 + "values = [20.0]\n",
                "parameter[0].values: only with [optimizer] method = \"grid\"");
    expectError(head + measured + beta2 + "values = [20.0, 40.0]\n[optimizer]\nmethod = \"grid\"\n",
                "parameter[0].values: every value must be in [min, max]");
    expectError(head + "set = { seed = 3 }\n" + measured + kBeta1Bounds,
                "set.seed: is set by the calibration");
    expectError(head + "bogus = 1\n" + measured + kBeta1Bounds, "bogus: unknown key");
    expectError(head + "stop_factor = 1.5\n" + measured + kBeta1Bounds,
                "stop_factor: must be 0 (never stop a trial) or >= 2");
    expectError(head + "set = { \"clock.stop_convergence\" = 1e-9 }\n" + measured + kBeta1Bounds,
                "set.clock.stop_convergence: is set by the calibration");
    expectError(head + measured + "[beta1]\nmin = 1e-11\nmax = 1e-9\nbogus = 1\n",
                "beta1.bogus: unknown key");
    expectError("schema_version = 1\nscene = \"nowhere.toml\"\n" + measured + kBeta1Bounds,
                "nowhere.toml: cannot open scenario file");
}
