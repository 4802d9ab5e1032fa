/// Packing cache: a hit is bit-identical to a fresh generation, any spec change misses, a
/// damaged file is rejected and rewritten, concurrent writers never leave a torn file.

#include <agedem/engine/PackingCache.hpp>

#include <gtest/gtest.h>

#include <unistd.h>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

using namespace agedem::engine;
namespace fs = std::filesystem;

namespace {

PackingSpec smallSpec(std::uint64_t seed = 3) {
    PackingSpec spec;
    const double side = std::cbrt(150.0 * 4.0 / 3.0 * std::numbers::pi * 1.04 / 0.6);
    spec.domain = BoxDomain{Vec3::Zero(), Vec3::Constant(side)};
    spec.radius = RadiusField::uniform(1.0, 0.2);
    spec.count = 150;
    spec.porosity = 0.40;
    spec.seed = seed;
    return spec;
}

/// A fresh directory per test, removed afterwards.
class PackingCacheTest : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir =
            fs::temp_directory_path() / ("agedem-packing-cache-" + std::string(info->name()) + "-" +
                                         std::to_string(static_cast<unsigned long>(::getpid())));
        fs::remove_all(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    fs::path dir;
};

std::string readAll(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
void writeAll(const fs::path& p, const std::string& s) {
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f.write(s.data(), static_cast<std::streamsize>(s.size()));
}

}  // namespace

TEST_F(PackingCacheTest, HitIsBitIdenticalToFreshGeneration) {
    const PackingSpec spec = smallSpec();
    const PackingResult fresh = generatePacking(spec);
    PackingCache cache(dir);
    const PackingResult first = cache.getOrGenerate(spec);
    EXPECT_EQ(cache.lastLookup(), PackingCache::Lookup::Miss);
    ASSERT_TRUE(fs::exists(cache.pathFor(spec)));
    const PackingResult second = cache.getOrGenerate(spec);
    EXPECT_EQ(cache.lastLookup(), PackingCache::Lookup::Hit);
    EXPECT_EQ(packingHash(first), packingHash(fresh));
    EXPECT_EQ(packingHash(second), packingHash(fresh));
    EXPECT_EQ(second.stats.count, fresh.stats.count);
    EXPECT_EQ(second.stats.contactPairs, fresh.stats.contactPairs);
    EXPECT_EQ(second.stats.gapTolerance, fresh.stats.gapTolerance);
    EXPECT_EQ(second.stats.porosity, fresh.stats.porosity);
    EXPECT_EQ(second.stats.message, fresh.stats.message);
    // The convenience entry point reads the same file.
    EXPECT_EQ(packingHash(generatePackingCached(spec, dir.string())), packingHash(fresh));
}

TEST_F(PackingCacheTest, EveryFieldIsPartOfTheKey) {
    const PackingSpec base = smallSpec();
    std::vector<PackingSpec> variants;
    auto add = [&](auto change) {
        PackingSpec s = base;
        change(s);
        variants.push_back(s);
    };
    add([](PackingSpec& s) { s.seed = 4; });
    add([](PackingSpec& s) { s.count = 151; });
    add([](PackingSpec& s) { s.porosity = std::nextafter(s.porosity, 1.0); });
    add([](PackingSpec& s) { s.radius.relativeSpread = 0.21; });
    add([](PackingSpec& s) { s.radius.kind = RadiusField::Kind::Radial; });
    add([](PackingSpec& s) { s.maxOverlapFraction *= 2; });
    add([](PackingSpec& s) { s.jammedOverlap *= 2; });
    add([](PackingSpec& s) { s.contactGapFraction *= 2; });
    add([](PackingSpec& s) { s.forceRatio *= 2; });
    add([](PackingSpec& s) { s.maxIterations += 1; });
    add([](PackingSpec& s) { std::get<BoxDomain>(s.domain).hi.x() += 1e-12; });
    add([](PackingSpec& s) { s.domain = CylinderDomain{}; });
    add([](PackingSpec& s) { s.domain = HemisphereDomain{}; });
    add([](PackingSpec& s) { s.domain = HemisphereDomain{Vec3::Zero(), 1.0, false}; });
    const std::uint64_t k0 = packingCacheKey(base);
    for (std::size_t v = 0; v < variants.size(); ++v) {
        EXPECT_NE(packingCacheKey(variants[v]), k0) << "variant " << v;
        for (std::size_t w = 0; w < v; ++w)
            EXPECT_NE(packingCacheKey(variants[v]), packingCacheKey(variants[w]))
                << v << " vs " << w;
    }
    EXPECT_EQ(packingCacheKey(base), packingCacheKey(smallSpec()));

    PackingCache cache(dir);
    cache.store(base, generatePacking(base));
    EXPECT_TRUE(cache.load(base).has_value());
    EXPECT_FALSE(cache.load(variants[0]).has_value());
    EXPECT_EQ(cache.lastLookup(), PackingCache::Lookup::Miss);
}

TEST_F(PackingCacheTest, DamagedFileIsRejectedAndRegenerated) {
    const PackingSpec spec = smallSpec();
    const PackingResult fresh = generatePacking(spec);
    PackingCache cache(dir);
    cache.store(spec, fresh);
    const fs::path path = cache.pathFor(spec);
    const std::string good = readAll(path);

    // One flipped bit anywhere (header, payload, checksum), a truncation, an empty file, or
    // another spec's file under this name: each is rejected.
    std::vector<std::string> bad;
    for (std::size_t at : {std::size_t{0}, std::size_t{13}, good.size() / 2, good.size() - 1}) {
        std::string b = good;
        b[at] = static_cast<char>(b[at] ^ 0x04);
        bad.push_back(b);
    }
    bad.push_back(good.substr(0, good.size() - 9));
    bad.push_back(good.substr(0, 20));
    bad.push_back(std::string());
    {
        PackingCache other(dir / "other");
        const PackingSpec s2 = smallSpec(9);
        other.store(s2, generatePacking(s2));
        bad.push_back(readAll(other.pathFor(s2)));
    }
    for (std::size_t k = 0; k < bad.size(); ++k) {
        writeAll(path, bad[k]);
        EXPECT_FALSE(cache.load(spec).has_value()) << "damage " << k;
        EXPECT_EQ(cache.lastLookup(), PackingCache::Lookup::Rejected) << "damage " << k;
    }
    // getOrGenerate regenerates the right packing and repairs the file.
    const PackingResult again = cache.getOrGenerate(spec);
    EXPECT_EQ(cache.lastLookup(), PackingCache::Lookup::Rejected);
    EXPECT_EQ(packingHash(again), packingHash(fresh));
    const std::optional<PackingResult> repaired = cache.load(spec);
    ASSERT_TRUE(repaired.has_value());
    EXPECT_EQ(packingHash(*repaired), packingHash(fresh));
}

TEST_F(PackingCacheTest, ConcurrentWritersNeverLeaveATornFile) {
    const PackingSpec spec = smallSpec();
    const PackingResult fresh = generatePacking(spec);
    const std::uint64_t want = packingHash(fresh);
    PackingCache cache(dir);
    std::atomic<bool> stop{false};
    std::atomic<int> torn{0}, hits{0};
    // Readers load while writers replace the file; every load is a miss or the exact packing.
    std::thread reader([&] {
        PackingCache mine(dir);
        while (!stop) {
            if (auto p = mine.load(spec)) {
                ++hits;
                if (packingHash(*p) != want) ++torn;
            } else if (mine.lastLookup() == PackingCache::Lookup::Rejected) {
                ++torn;
            }
        }
    });
    std::vector<std::thread> writers;
    for (int w = 0; w < 4; ++w)
        writers.emplace_back([&] {
            PackingCache mine(dir);
            for (int k = 0; k < 25; ++k) mine.store(spec, fresh);
        });
    for (std::thread& t : writers) t.join();
    stop = true;
    reader.join();
    EXPECT_EQ(torn.load(), 0);
    ASSERT_TRUE(cache.load(spec).has_value());
    EXPECT_EQ(packingHash(*cache.load(spec)), want);
    // No temporary file is left behind.
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        (void)e;
        ++files;
    }
    EXPECT_EQ(files, 1);
    (void)hits;
}

TEST_F(PackingCacheTest, EmptyDirectoryMeansNoCache) {
    EXPECT_THROW(PackingCache(fs::path()), ParameterError);
    const PackingSpec spec = smallSpec();
    EXPECT_EQ(packingHash(generatePackingCached(spec, "")), packingHash(generatePacking(spec)));
}
