#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include <agedem/surface/PsdParameters.hpp>

namespace agedem::surface {
namespace {

PsdParameters paperParams() {
    PsdParameters p;
    p.hurst = 0.8;
    p.rollOff = 0.5e6;
    p.rmsHeight = 621e-9;
    p.size = 50e-6;
    p.grid = 64;
    return p;
}

void expectRejected(const PsdParameters& p, const std::string& name) {
    try {
        p.validate();
        FAIL() << "expected rejection naming " << name;
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
}

TEST(PsdParameters, AcceptsPaperValues) {
    EXPECT_NO_THROW(paperParams().validate());
}

TEST(PsdParameters, RejectsHurstOutsideUnitInterval) {
    for (double h : {0.0, -0.1, 1.3}) {
        PsdParameters p = paperParams();
        p.hurst = h;
        expectRejected(p, "surface.hurst");
    }
    PsdParameters p = paperParams();
    p.hurst = 1.0;
    EXPECT_NO_THROW(p.validate());
}

TEST(PsdParameters, RejectsShortCutoffNotAboveRollOff) {
    PsdParameters p = paperParams();
    p.shortCutoff = p.rollOff;
    expectRejected(p, "surface.qs");
    p.shortCutoff = 0.5 * p.rollOff;
    expectRejected(p, "surface.qs");
    p.shortCutoff = 2.0 * p.nyquist();  // beyond what the grid can carry
    expectRejected(p, "surface.qs");
}

TEST(PsdParameters, RejectsNonPositiveRmsAndSize) {
    for (double v : {0.0, -1e-9}) {
        PsdParameters p = paperParams();
        p.rmsHeight = v;
        expectRejected(p, "surface.rms");
        p = paperParams();
        p.size = v;
        expectRejected(p, "surface.size");
    }
}

TEST(PsdParameters, RejectsTinyGridAndBadRollOff) {
    PsdParameters p = paperParams();
    p.grid = 1;
    expectRejected(p, "surface.grid");
    p = paperParams();
    p.rollOff = 0.0;
    expectRejected(p, "surface.rolloff");
}

TEST(PsdParameters, DefaultShortCutoffIsNyquist) {
    const PsdParameters p = paperParams();
    EXPECT_DOUBLE_EQ(p.effectiveShortCutoff(), 3.141592653589793 * 64 / 50e-6);
}

}  // namespace
}  // namespace agedem::surface
