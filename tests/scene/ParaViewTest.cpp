// ParaView files and figure data of a loaded bonded block (docs/outputs.md): the files are
// parsed back and compared with the simulation they were written from; the platen contact
// forces must add up to the wall force (the force balance of the platen).
#include <agedem/scene/FigureData.hpp>
#include <agedem/scene/Output.hpp>
#include <agedem/scene/ParaView.hpp>
#include <agedem/test/Blocks.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace agedem;
using engine::BondIndex;
using engine::Vec3;
namespace fs = std::filesystem;

namespace {

constexpr double kR = 1e-5;       // particle radius, m
constexpr double kTarget = 0.05;  // platen force, N
constexpr std::size_t kLid = 1;   // the servo wall of addServoPlatens
constexpr double kShrink = 0.7;   // diameter ratio given to one bond
constexpr double kTime = 7200.0;  // physical time of the snapshot, s
constexpr BondIndex kShrunk = 0;  // bonds the fixture edits
constexpr BondIndex kCorroded = 5;
constexpr BondIndex kSheared = 9;

/// A 3 x 3 x 3 bonded block under the servo lid, relaxed; then one bond shrunk, two broken
/// (stress corrosion and shear) and relaxed again, as a clock would leave it.
struct Loaded {
    engine::Simulation sim;
    std::vector<Vec3> reference;  // positions before loading, m
};

engine::RelaxSettings relaxSettings() {
    engine::RelaxSettings rs;
    rs.ratio = 1e-5;
    rs.maxCycles = 200000;
    return rs;
}

const Loaded& loaded() {
    static const Loaded l = [] {
        Loaded out;
        test::buildBondedBlock(out.sim, 3, 3, 3, kR, 5);
        test::addServoPlatens(out.sim, kR, kTarget);
        out.reference = out.sim.particles().position();
        if (!out.sim.relax(relaxSettings()).converged)
            throw std::runtime_error("fixture: loading did not converge");
        out.sim.setBondRadius(kShrunk, kShrink * out.sim.bonds()->radius0[kShrunk]);
        out.sim.breakBond(kCorroded, engine::FailureCause::StressCorrosion);
        out.sim.breakBond(kSheared, engine::FailureCause::Shear);
        if (!out.sim.relax(relaxSettings()).converged)
            throw std::runtime_error("fixture: relaxation after the failures did not converge");
        out.sim.setTime(kTime);
        return out;
    }();
    return l;
}

fs::path tempDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("agedem_test_paraview_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    if (!in) throw std::runtime_error(p.string() + ": cannot read");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string attribute(const std::string& tag, const std::string& name) {
    const std::string key = name + "=\"";
    const auto b = tag.find(key);
    if (b == std::string::npos) return "";
    const auto e = tag.find('"', b + key.size());
    return tag.substr(b + key.size(), e - b - key.size());
}

/// A .vtu read back the way a reader of the format would: the Piece's counts and every
/// DataArray of each section by name, with its declared component count.
struct Vtu {
    std::size_t points = 0, cells = 0;
    struct Array {
        std::string type;
        int components = 1;
        std::vector<double> values;
    };
    std::map<std::string, Array> pointData, cellData, pointsArray, cellsArrays;

    static std::map<std::string, Array> arrays(const std::string& text,
                                               const std::string& section) {
        std::map<std::string, Array> out;
        const auto b = text.find("<" + section + ">");
        const auto e = text.find("</" + section + ">");
        if (b == std::string::npos || e == std::string::npos) {
            ADD_FAILURE() << "no section " << section;
            return out;
        }
        std::size_t at = b;
        while ((at = text.find("<DataArray", at)) != std::string::npos && at < e) {
            const auto close = text.find('>', at);
            const std::string tag = text.substr(at, close - at);
            const auto end = text.find("</DataArray>", close);
            Array a;
            a.type = attribute(tag, "type");
            const std::string nc = attribute(tag, "NumberOfComponents");
            a.components = nc.empty() ? 1 : std::stoi(nc);
            std::istringstream values(text.substr(close + 1, end - close - 1));
            double v = 0.0;
            while (values >> v) a.values.push_back(v);
            EXPECT_TRUE(values.eof()) << "unparsable value in " << attribute(tag, "Name");
            EXPECT_EQ(attribute(tag, "format"), "ascii");
            out[attribute(tag, "Name")] = a;
            at = end;
        }
        return out;
    }

    static Vtu read(const fs::path& p) {
        const std::string text = slurp(p);
        Vtu v;
        EXPECT_NE(text.find("<VTKFile type=\"UnstructuredGrid\""), std::string::npos);
        const auto piece = text.find("<Piece");
        EXPECT_NE(piece, std::string::npos);
        const std::string tag = text.substr(piece, text.find('>', piece) - piece);
        v.points = std::stoul(attribute(tag, "NumberOfPoints"));
        v.cells = std::stoul(attribute(tag, "NumberOfCells"));
        v.pointData = arrays(text, "PointData");
        v.cellData = arrays(text, "CellData");
        v.pointsArray = arrays(text, "Points");
        v.cellsArrays = arrays(text, "Cells");
        // Every array is as long as its section says, so ParaView would accept it.
        for (const auto& [name, a] : v.pointData)
            EXPECT_EQ(a.values.size(), v.points * a.components) << name;
        for (const auto& [name, a] : v.cellData)
            EXPECT_EQ(a.values.size(), v.cells * a.components) << name;
        EXPECT_EQ(v.pointsArray.at("points").values.size(), 3 * v.points);
        EXPECT_EQ(v.pointsArray.at("points").components, 3);
        EXPECT_EQ(v.cellsArrays.at("types").values.size(), v.cells);
        EXPECT_EQ(v.cellsArrays.at("offsets").values.size(), v.cells);
        return v;
    }

    Vec3 point(std::size_t k) const {
        const auto& x = pointsArray.at("points").values;
        return {x[3 * k], x[3 * k + 1], x[3 * k + 2]};
    }
    /// The nodes of cell c (from offsets and connectivity).
    std::vector<std::size_t> nodes(std::size_t c) const {
        const auto& off = cellsArrays.at("offsets").values;
        const auto& con = cellsArrays.at("connectivity").values;
        const auto b = static_cast<std::size_t>(c == 0 ? 0.0 : off[c - 1]);
        const auto e = static_cast<std::size_t>(off[c]);
        std::vector<std::size_t> out;
        for (std::size_t k = b; k < e; ++k) out.push_back(static_cast<std::size_t>(con[k]));
        return out;
    }
};

// The files keep 10 significant digits (formatNumber).
void expectClose(const Vec3& a, const Vec3& b, double scale) {
    EXPECT_NEAR(a.x(), b.x(), 1e-9 * scale);
    EXPECT_NEAR(a.y(), b.y(), 1e-9 * scale);
    EXPECT_NEAR(a.z(), b.z(), 1e-9 * scale);
}

struct CsvRows {
    std::string header;
    std::vector<std::vector<double>> rows;
};

CsvRows readCsv(const fs::path& p) {
    std::ifstream in(p);
    CsvRows out;
    std::getline(in, out.header);
    std::string line;
    while (std::getline(in, line)) {
        std::vector<double> row;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
        out.rows.push_back(row);
    }
    return out;
}

}  // namespace

TEST(ParaView, ParticlesFileHoldsCentresRadiiDisplacementsAndIds) {
    const Loaded& l = loaded();
    const auto& ps = l.sim.particles();
    const fs::path f = tempDir("particles") / "particles.vtu";
    scene::writeParticlesVtu(l.sim, l.reference, f);
    const Vtu v = Vtu::read(f);
    ASSERT_EQ(v.points, ps.size());
    ASSERT_EQ(v.cells, ps.size());
    const auto& radius = v.pointData.at("radius").values;
    const auto& disp = v.pointData.at("displacement");
    const auto& ids = v.pointData.at("id").values;
    EXPECT_EQ(disp.components, 3);
    double largest = 0.0;
    for (std::size_t p = 0; p < ps.size(); ++p)
        largest = std::max(largest, (ps.position()[p] - l.reference[p]).norm());
    // Loading squeezes the block: a file of zeros would not pass.
    EXPECT_GT(largest, 1e-4 * kR);
    for (std::size_t p = 0; p < ps.size(); ++p) {
        expectClose(v.point(p), ps.position()[p], kR);
        EXPECT_NEAR(radius[p], ps.radius()[p], 1e-9 * kR);
        const Vec3 d(disp.values[3 * p], disp.values[3 * p + 1], disp.values[3 * p + 2]);
        expectClose(d, ps.position()[p] - l.reference[p], largest);
        EXPECT_EQ(ids[p], static_cast<double>(ps.id()[p]));
        EXPECT_EQ(v.cellsArrays.at("types").values[p], 1.0);  // VTK_VERTEX
        EXPECT_EQ(v.nodes(p), std::vector<std::size_t>{p});
    }
}

TEST(ParaView, ParticlesWithoutReferenceHaveZeroDisplacementAndAWrongReferenceThrows) {
    const Loaded& l = loaded();
    const fs::path f = tempDir("particles_noref") / "particles.vtu";
    scene::writeParticlesVtu(l.sim, {}, f);
    const Vtu v = Vtu::read(f);
    for (double d : v.pointData.at("displacement").values) EXPECT_EQ(d, 0.0);
    std::vector<Vec3> shortReference(l.reference.begin(), l.reference.end() - 1);
    EXPECT_THROW(scene::writeParticlesVtu(l.sim, shortReference, f), std::invalid_argument);
}

TEST(ParaView, BondsFileHoldsEveryBondWithRatioStateAndCause) {
    const Loaded& l = loaded();
    const engine::BondStore& bs = *l.sim.bonds();
    const fs::path f = tempDir("bonds") / "bonds.vtu";
    scene::writeBondsVtu(l.sim, f);
    const Vtu v = Vtu::read(f);
    ASSERT_EQ(v.points, l.sim.particles().size());
    ASSERT_EQ(v.cells, bs.size());  // broken bonds included
    const auto& ratio = v.cellData.at("diameter_ratio").values;
    const auto& state = v.cellData.at("state").values;
    const auto& cause = v.cellData.at("cause").values;
    const auto& force = v.cellData.at("normal_force").values;
    std::size_t broken = 0;
    for (std::size_t b = 0; b < bs.size(); ++b) {
        const auto bi = static_cast<BondIndex>(b);
        EXPECT_EQ(v.cellsArrays.at("types").values[b], 3.0);  // VTK_LINE
        EXPECT_EQ(v.nodes(b), (std::vector<std::size_t>{bs.i[b], bs.j[b]}));
        EXPECT_NEAR(ratio[b], bi == kShrunk ? kShrink : 1.0, 1e-9);
        EXPECT_EQ(state[b], bs.isActive(bi) ? 0.0 : 1.0);
        broken += state[b] == 1.0 ? 1 : 0;
        const double expected = bi == kCorroded
                                    ? static_cast<double>(engine::FailureCause::StressCorrosion)
                                : bi == kSheared ? static_cast<double>(engine::FailureCause::Shear)
                                                 : scene::kCauseActive;
        EXPECT_EQ(cause[b], expected) << "bond " << b;
        const double fn = l.sim.bondLoads(bi).fn;
        EXPECT_NEAR(force[b], fn, 1e-9 * std::abs(fn)) << "bond " << b;
    }
    EXPECT_EQ(broken, 2u);
    EXPECT_EQ(force[kCorroded], 0.0);
}

TEST(ParaView, BondsFileMarksABreakWithoutALoggedFailureAsUnknown) {
    engine::Simulation sim;
    test::buildBondedBlock(sim, 2, 1, 1, kR, 1, {.contacts = false});
    ASSERT_EQ(sim.bonds()->size(), 1u);
    sim.bonds()->markBroken(0);  // behind the engine's back: no failure record
    const fs::path f = tempDir("bonds_unknown") / "bonds.vtu";
    scene::writeBondsVtu(sim, f);
    const Vtu v = Vtu::read(f);
    ASSERT_EQ(v.cells, 1u);
    EXPECT_EQ(v.cellData.at("state").values[0], 1.0);
    EXPECT_EQ(v.cellData.at("cause").values[0], scene::kCauseUnknown);
}

TEST(ParaView, ASimulationWithoutBondsOrContactsWritesEmptyGrids) {
    engine::Simulation sim;
    sim.particles().add(Vec3::Zero(), kR, 2650);
    sim.computeForces();
    const fs::path dir = tempDir("empty");
    scene::writeBondsVtu(sim, dir / "bonds.vtu");
    const Vtu b = Vtu::read(dir / "bonds.vtu");
    EXPECT_EQ(b.points, 1u);
    EXPECT_EQ(b.cells, 0u);
    scene::writeContactsVtu(sim, dir / "contacts.vtu");
    const Vtu c = Vtu::read(dir / "contacts.vtu");
    EXPECT_EQ(c.points, 0u);
    EXPECT_EQ(c.cells, 0u);
}

TEST(ParaView, ContactsFileHoldsEveryTouchingContact) {
    const Loaded& l = loaded();
    const auto records = l.sim.contactRecords();
    const auto& pos = l.sim.particles().position();
    const fs::path f = tempDir("contacts") / "contacts.vtu";
    scene::writeContactsVtu(l.sim, f);
    const Vtu v = Vtu::read(f);
    ASSERT_EQ(v.cells, records.size());
    ASSERT_EQ(v.points, 2 * records.size());
    std::size_t pairs = 0, lid = 0;
    for (std::size_t c = 0; c < records.size(); ++c) {
        const auto& r = records[c];
        EXPECT_EQ(v.cellData.at("wall").values[c], static_cast<double>(r.wall));
        EXPECT_NEAR(v.cellData.at("normal_force").values[c], r.normalForce, 1e-9 * r.normalForce);
        const auto n = v.nodes(c);
        ASSERT_EQ(n.size(), 2u);
        expectClose(v.point(n[0]), pos[r.i], kR);
        expectClose(v.point(n[1]), r.wall < 0 ? pos[r.j] : r.point, kR);
        pairs += r.wall < 0 ? 1 : 0;
        lid += r.wall == static_cast<int>(kLid) ? 1 : 0;
    }
    // The loaded block touches the lid and has touching neighbours: both kinds were written.
    EXPECT_GT(pairs, 0u);
    EXPECT_GT(lid, 0u);
}

TEST(ParaView, CollectionListsItsFilesAndTimes) {
    const fs::path dir = tempDir("pvd");
    scene::PvdCollection c;
    c.add(0.0, "particles_0000.vtu");
    c.add(86400.0, "a&b.vtu");
    c.write(dir / "particles.pvd");
    const std::string text = slurp(dir / "particles.pvd");
    std::vector<std::string> times, files;
    for (std::size_t at = 0; (at = text.find("<DataSet", at)) != std::string::npos; ++at) {
        const std::string tag = text.substr(at, text.find("/>", at) - at);
        times.push_back(attribute(tag, "timestep"));
        files.push_back(attribute(tag, "file"));
    }
    EXPECT_EQ(times, (std::vector<std::string>{"0", "86400"}));
    EXPECT_EQ(files, (std::vector<std::string>{"particles_0000.vtu", "a&amp;b.vtu"}));
    EXPECT_NE(text.find("<VTKFile type=\"Collection\""), std::string::npos);
    EXPECT_FALSE(fs::exists(dir / "particles.pvd.tmp"));
    EXPECT_THROW(c.add(std::numeric_limits<double>::quiet_NaN(), "x.vtu"), std::invalid_argument);
}

TEST(ParaView, SeriesWritesNumberedFilesAndThreeCollections) {
    const Loaded& l = loaded();
    const fs::path dir = tempDir("series") / "paraview";
    scene::ParaViewSeries series(dir, l.reference);
    engine::Simulation early = l.sim.clone();
    early.setTime(0.0);
    series.write(early);
    series.write(l.sim);
    EXPECT_EQ(series.count(), 2u);
    for (const char* kind : {"particles", "bonds", "contacts"}) {
        for (const char* n : {"0000", "0001"})
            EXPECT_TRUE(fs::exists(dir / (std::string(kind) + "_" + n + ".vtu"))) << kind << n;
        const std::string pvd = slurp(dir / (std::string(kind) + ".pvd"));
        EXPECT_NE(pvd.find("timestep=\"0\" group=\"\" part=\"0\" file=\"" + std::string(kind) +
                           "_0000.vtu\""),
                  std::string::npos)
            << pvd;
        EXPECT_NE(pvd.find("timestep=\"" + scene::formatNumber(kTime) +
                           "\" group=\"\" part=\"0\" file=\"" + std::string(kind) + "_0001.vtu\""),
                  std::string::npos)
            << pvd;
    }
}

TEST(FigureData, PlatenContactForcesAddUpToTheWallForce) {
    const Loaded& l = loaded();
    const fs::path dir = tempDir("figure_platen");
    double total[2] = {0.0, 0.0};
    for (std::size_t w : {std::size_t{0}, kLid}) {
        const fs::path f = dir / ("platen_" + std::to_string(w) + ".csv");
        scene::writePlatenContactsCsv(l.sim, w, f);
        const CsvRows csv = readCsv(f);
        EXPECT_EQ(csv.header, "x_m,y_m,normal_force_N");
        std::size_t expected = 0;
        for (const auto& r : l.sim.contactRecords()) {
            if (r.wall != static_cast<int>(w)) continue;
            ASSERT_LT(expected, csv.rows.size());
            EXPECT_NEAR(csv.rows[expected][0], r.point.x(), 1e-9 * kR);
            EXPECT_NEAR(csv.rows[expected][1], r.point.y(), 1e-9 * kR);
            ++expected;
        }
        ASSERT_EQ(csv.rows.size(), expected);
        ASSERT_GT(expected, 0u);
        for (const auto& row : csv.rows) {
            EXPECT_GT(row[2], 0.0);
            total[w == kLid ? 1 : 0] += row[2];
        }
        EXPECT_NEAR(total[w == kLid ? 1 : 0], l.sim.wallForce(w), 1e-8 * l.sim.wallForce(w));
    }
    // Physics: the servo holds its target, and at equilibrium (no gravity) the base carries what
    // the lid pushes.
    EXPECT_NEAR(total[1], kTarget, 1e-3 * kTarget);
    EXPECT_NEAR(total[0], total[1], 1e-3 * kTarget);
    EXPECT_THROW(scene::writePlatenContactsCsv(l.sim, 7, dir / "x.csv"), std::invalid_argument);
}

TEST(FigureData, ForceChainsHoldEveryLoadedBondAndParticleContact) {
    const Loaded& l = loaded();
    const engine::BondStore& bs = *l.sim.bonds();
    const auto& pos = l.sim.particles().position();
    const fs::path f = tempDir("figure_chains") / "force_chains.csv";
    scene::writeForceChainsCsv(l.sim, f);
    const CsvRows csv = readCsv(f);
    EXPECT_EQ(csv.header, "x1_m,y1_m,z1_m,x2_m,y2_m,z2_m,force_N");
    struct Link {
        Vec3 a, b;
        double force;
    };
    std::vector<Link> expected;
    for (std::size_t b = 0; b < bs.size(); ++b) {
        const double fn = std::abs(l.sim.bondLoads(static_cast<BondIndex>(b)).fn);
        if (fn > 0.0) expected.push_back({pos[bs.i[b]], pos[bs.j[b]], fn});
    }
    // Under load every intact bond carries force; the two broken ones carry none.
    EXPECT_EQ(expected.size(), bs.size() - 2);
    std::size_t contacts = 0;
    for (const auto& r : l.sim.contactRecords())
        if (r.wall < 0) {
            expected.push_back({pos[r.i], pos[r.j], r.normalForce});
            ++contacts;
        }
    EXPECT_GT(contacts, 0u);
    ASSERT_EQ(csv.rows.size(), expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) {
        const auto& row = csv.rows[k];
        ASSERT_EQ(row.size(), 7u);
        expectClose(Vec3(row[0], row[1], row[2]), expected[k].a, kR);
        expectClose(Vec3(row[3], row[4], row[5]), expected[k].b, kR);
        EXPECT_NEAR(row[6], expected[k].force, 1e-9 * expected[k].force);
    }
}
