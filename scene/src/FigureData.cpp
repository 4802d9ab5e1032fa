/// Figure data files (docs/outputs.md, "Figure data"): plain CSV with a header line, numbers as
/// formatNumber writes them, so gnuplot and the tests read them the same way.

#include <agedem/scene/FigureData.hpp>
#include <agedem/scene/Output.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace agedem::scene {

namespace fs = std::filesystem;
using engine::Vec3;

void writePlatenContactsCsv(const engine::Simulation& sim, std::size_t servoWall,
                            const fs::path& path) {
    if (servoWall >= sim.wallCount())
        throw std::invalid_argument("writePlatenContactsCsv: wall " + std::to_string(servoWall) +
                                    " does not exist (" + std::to_string(sim.wallCount()) +
                                    " walls)");
    std::string s = "x_m,y_m,normal_force_N\n";
    for (const engine::ContactRecord& c : sim.contactRecords()) {
        if (c.wall != static_cast<int>(servoWall) || !(c.normalForce > 0.0)) continue;
        s += formatNumber(c.point.x()) + "," + formatNumber(c.point.y()) + "," +
             formatNumber(c.normalForce) + "\n";
    }
    writeAtomically(path, s);
}

void writeForceChainsCsv(const engine::Simulation& sim, const fs::path& path) {
    const auto& pos = sim.particles().position();
    std::string s = "x1_m,y1_m,z1_m,x2_m,y2_m,z2_m,force_N\n";
    auto row = [&](const Vec3& a, const Vec3& b, double f) {
        s += formatNumber(a.x()) + "," + formatNumber(a.y()) + "," + formatNumber(a.z()) + "," +
             formatNumber(b.x()) + "," + formatNumber(b.y()) + "," + formatNumber(b.z()) + "," +
             formatNumber(f) + "\n";
    };
    if (const engine::BondStore* bs = sim.bonds()) {
        for (std::size_t b = 0; b < bs->size(); ++b) {
            const auto bi = static_cast<engine::BondIndex>(b);
            if (!bs->isActive(bi)) continue;
            const double f = std::abs(sim.bondLoads(bi).fn);
            if (f > 0.0) row(pos[bs->i[b]], pos[bs->j[b]], f);
        }
    }
    for (const engine::ContactRecord& c : sim.contactRecords())
        if (c.wall < 0 && c.normalForce > 0.0) row(pos[c.i], pos[c.j], c.normalForce);
    writeAtomically(path, s);
}

}  // namespace agedem::scene
