#include <agedem/corrosion/CorrosionLaw.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace agedem::corrosion {
namespace {

TEST(CorrosionLaw, ValidateNamesTheParameter) {
    CorrosionLaw law;
    law.beta1 = -1.0;
    try {
        law.validate();
        FAIL() << "expected ParameterError";
    } catch (const engine::ParameterError& e) {
        EXPECT_NE(std::string(e.what()).find("corrosion.beta1: must be > 0"), std::string::npos)
            << e.what();
    }
    law = CorrosionLaw{};
    law.beta2 = -0.1;
    EXPECT_THROW(law.validate(), engine::ParameterError);
    law = CorrosionLaw{};
    law.implosionFraction = 1.0;
    EXPECT_THROW(law.validate(), engine::ParameterError);
    law = CorrosionLaw{};
    law.activationStress = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(law.validate(), engine::ParameterError);
    EXPECT_NO_THROW(CorrosionLaw{}.validate());
    // A negative activation stress corrodes bonds in compression: only when asked for.
    law = CorrosionLaw{};
    law.activationStress = -1e6;
    EXPECT_THROW(law.validate(), engine::ParameterError);
    law.allowNegativeActivation = true;
    EXPECT_NO_THROW(law.validate());
}

TEST(CorrosionLaw, RateFollowsEquationOne) {
    CorrosionLaw law{2e-12, 30.0, 100e6, 0.01};
    // Paper Eq. 1: zero below sigma_a, beta1 exp(beta2 sigma/sigma_c) above.
    EXPECT_EQ(law.rate(99e6, 750e6), 0.0);
    const double r1 = 2e-12 * std::exp(30.0 * 100.0 / 750.0);
    EXPECT_NEAR(law.rate(100e6, 750e6), r1, 1e-13 * r1);
    const double r2 = 2e-12 * std::exp(30.0 * 0.8);
    EXPECT_NEAR(law.rate(600e6, 750e6), r2, 1e-13 * r2);
    EXPECT_DOUBLE_EQ(law.logRate(600e6, 750e6), std::log(2e-12) + 24.0);
}

TEST(CorrosionLaw, LogSpaceNeverOverflowsOrNaN) {
    CorrosionLaw law{1e-12, 100.0, 0.0, 0.01};
    EXPECT_TRUE(std::isfinite(law.rate(1e20, 1.0)));  // saturates, no inf
    EXPECT_TRUE(std::isfinite(law.logRate(0.999, 1.0)));
    // A huge time estimate is +inf, never NaN; an impossible one (inactive) is +inf too.
    CorrosionLaw slow{1e-300, 0.0, 0.0, 0.01};
    EXPECT_EQ(slow.timeToShrink(1e300, 0.0, 1.0), std::numeric_limits<double>::infinity());
    CorrosionLaw gated{1e-12, 10.0, 5.0, 0.01};
    EXPECT_EQ(gated.timeToShrink(1e-6, 4.0, 10.0), std::numeric_limits<double>::infinity());
    EXPECT_EQ(gated.timeToShrink(0.0, 6.0, 10.0), 0.0);
    EXPECT_NEAR(gated.timeToShrink(1e-6, 6.0, 10.0), 1e-6 / (1e-12 * std::exp(6.0)), 1e-3);
}

}  // namespace
}  // namespace agedem::corrosion
