#include <agedem/scene/FigureData.hpp>
#include <agedem/scene/Output.hpp>
#include <agedem/scene/ParaView.hpp>
#include <agedem/scene/Snapshots.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

namespace agedem::scene {

namespace fs = std::filesystem;

namespace {

/// The ParaView series of one run, continued across a resume through paraview/index.csv
/// (time, file stem) and paraview/reference.csv (the t = 0 positions).
class Series {
  public:
    explicit Series(fs::path dir) : m_dir(std::move(dir)) {
        std::ifstream idx(m_dir / "index.csv");
        std::string line;
        while (std::getline(idx, line)) {
            const auto comma = line.find(',');
            if (comma == std::string::npos) continue;
            m_entries.push_back({std::stod(line.substr(0, comma)), line.substr(comma + 1)});
        }
        std::ifstream ref(m_dir / "reference.csv");
        double x, y, z;
        char c1, c2;
        while (ref >> x >> c1 >> y >> c2 >> z) m_reference.emplace_back(x, y, z);
    }

    void write(const engine::Simulation& sim, double time) {
        fs::create_directories(m_dir);
        if (m_entries.empty() && m_reference.empty()) {
            m_reference = sim.particles().position();
            std::ostringstream os;
            for (const auto& p : m_reference)
                os << formatNumber(p.x()) << "," << formatNumber(p.y()) << ","
                   << formatNumber(p.z()) << "\n";
            writeAtomically(m_dir / "reference.csv", os.str());
        }
        char stem[32];
        std::snprintf(stem, sizeof stem, "%04zu", m_entries.size());
        const std::vector<engine::Vec3> reference = m_reference.size() == sim.particles().size()
                                                        ? m_reference
                                                        : std::vector<engine::Vec3>{};
        writeParticlesVtu(sim, reference, m_dir / ("particles_" + std::string(stem) + ".vtu"));
        writeBondsVtu(sim, m_dir / ("bonds_" + std::string(stem) + ".vtu"));
        writeContactsVtu(sim, m_dir / ("contacts_" + std::string(stem) + ".vtu"));
        m_entries.push_back({time, stem});
        std::ostringstream idx;
        PvdCollection particles, bonds, contacts;
        for (const auto& [t, s] : m_entries) {
            idx << formatNumber(t) << "," << s << "\n";
            particles.add(t, "particles_" + s + ".vtu");
            bonds.add(t, "bonds_" + s + ".vtu");
            contacts.add(t, "contacts_" + s + ".vtu");
        }
        particles.write(m_dir / "particles.pvd");
        bonds.write(m_dir / "bonds.pvd");
        contacts.write(m_dir / "contacts.pvd");
        writeAtomically(m_dir / "index.csv", idx.str());
    }

  private:
    fs::path m_dir;
    std::vector<std::pair<double, std::string>> m_entries;
    std::vector<engine::Vec3> m_reference;
};

}  // namespace

std::function<void(const engine::Simulation&, const corrosion::ConvergenceSample&)>
snapshotObserver(const ScenarioSpec& spec) {
    const fs::path dir = spec.output.dir;
    const double endTime = spec.corrosion ? spec.clock.endTime : 0.0;
    const std::vector<double> exact = spec.output.times;
    std::shared_ptr<Series> series;
    if (spec.output.paraview) series = std::make_shared<Series>(dir / "paraview");
    return [dir, endTime, exact, series](const engine::Simulation& sim,
                                         const corrosion::ConvergenceSample& s) {
        const bool start = s.time == 0.0;
        const bool end = s.time >= endTime;
        fs::create_directories(dir);
        // Figure data (paper Figs. 11 and 12): the platen's contact points and the force chains
        // right after load application and at the end.
        if (start || end) {
            const char* when = start ? "start" : "end";
            writePlatenContactsCsv(sim, sim.servo().wall,
                                   dir / ("platen_contacts_" + std::string(when) + ".csv"));
            writeForceChainsCsv(sim, dir / ("force_chains_" + std::string(when) + ".csv"));
        }
        if (series &&
            (start || end || std::find(exact.begin(), exact.end(), s.time) != exact.end()))
            series->write(sim, s.time);
    };
}

}  // namespace agedem::scene
