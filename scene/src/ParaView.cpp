/// VTK XML (.vtu, .pvd) written by hand (docs/outputs.md, "ParaView"): ASCII data arrays,
/// which every ParaView version reads and a test can parse back without a VTK library.

#include <agedem/scene/Output.hpp>
#include <agedem/scene/ParaView.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

namespace agedem::scene {

namespace fs = std::filesystem;
using engine::Vec3;

namespace {

constexpr int kVtkVertex = 1;
constexpr int kVtkLine = 3;

// A non-finite value would make the whole file unreadable for ParaView's ASCII parser, so it
// is an error here rather than a surprise there.
std::string number(double v, const char* array) {
    if (!std::isfinite(v))
        throw std::runtime_error(std::string("ParaView output: non-finite value in '") + array +
                                 "'");
    return formatNumber(v);
}

std::string xmlEscaped(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&apos;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

/// One unstructured grid being assembled: points, cells of a single type and their data arrays.
class VtuWriter {
  public:
    void addPoint(const Vec3& x) { m_points.push_back(x); }
    void addCell(std::vector<std::int64_t> nodes, int type) {
        for (std::int64_t n : nodes) m_connectivity.push_back(n);
        m_offsets.push_back(static_cast<std::int64_t>(m_connectivity.size()));
        m_types.push_back(type);
    }
    std::size_t pointCount() const { return m_points.size(); }
    std::size_t cellCount() const { return m_types.size(); }

    void pointScalars(const std::string& name, const std::vector<double>& v) {
        m_pointData += floatArray(name, v, 1);
    }
    void pointVectors(const std::string& name, const std::vector<Vec3>& v) {
        m_pointData += vectorArray(name, v);
    }
    void pointIntegers(const std::string& name, const std::vector<std::int64_t>& v) {
        m_pointData += intArray(name, "Int64", v);
    }
    void cellScalars(const std::string& name, const std::vector<double>& v) {
        m_cellData += floatArray(name, v, 1);
    }
    void cellVectors(const std::string& name, const std::vector<Vec3>& v) {
        m_cellData += vectorArray(name, v);
    }
    void cellIntegers(const std::string& name, const std::vector<std::int64_t>& v) {
        m_cellData += intArray(name, "Int32", v);
    }

    std::string text() const {
        std::string s;
        s += "<?xml version=\"1.0\"?>\n";
        // Version 0.1 of the XML format: the one every VTK and ParaView release reads (the ASCII
        // arrays need none of the later versions' binary headers).
        s += "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
             "byte_order=\"LittleEndian\">\n";
        s += "  <UnstructuredGrid>\n";
        s += "    <Piece NumberOfPoints=\"" + std::to_string(pointCount()) + "\" NumberOfCells=\"" +
             std::to_string(cellCount()) + "\">\n";
        s += "      <PointData>\n" + m_pointData + "      </PointData>\n";
        s += "      <CellData>\n" + m_cellData + "      </CellData>\n";
        s += "      <Points>\n" + vectorArray("points", m_points) + "      </Points>\n";
        s += "      <Cells>\n";
        s += intArray("connectivity", "Int64", m_connectivity);
        s += intArray("offsets", "Int64", m_offsets);
        std::vector<std::int64_t> types(m_types.begin(), m_types.end());
        s += intArray("types", "UInt8", types);
        s += "      </Cells>\n";
        s += "    </Piece>\n";
        s += "  </UnstructuredGrid>\n";
        s += "</VTKFile>\n";
        return s;
    }

  private:
    static std::string header(const std::string& name, const char* type, int components) {
        std::string h =
            "        <DataArray type=\"" + std::string(type) + "\" Name=\"" + name + "\"";
        if (components > 1) h += " NumberOfComponents=\"" + std::to_string(components) + "\"";
        return h + " format=\"ascii\">\n";
    }
    static constexpr const char* kFooter = "        </DataArray>\n";

    std::string floatArray(const std::string& name, const std::vector<double>& v,
                           int components) const {
        std::string s = header(name, "Float64", components);
        for (std::size_t k = 0; k < v.size(); ++k) {
            s += number(v[k], name.c_str());
            s += (k + 1) % 8 == 0 || k + 1 == v.size() ? '\n' : ' ';
        }
        return s + kFooter;
    }
    std::string vectorArray(const std::string& name, const std::vector<Vec3>& v) const {
        std::vector<double> flat;
        flat.reserve(3 * v.size());
        for (const Vec3& x : v) flat.insert(flat.end(), {x.x(), x.y(), x.z()});
        return floatArray(name, flat, 3);
    }
    static std::string intArray(const std::string& name, const char* type,
                                const std::vector<std::int64_t>& v) {
        std::string s = header(name, type, 1);
        for (std::size_t k = 0; k < v.size(); ++k) {
            s += std::to_string(v[k]);
            s += (k + 1) % 16 == 0 || k + 1 == v.size() ? '\n' : ' ';
        }
        return s + kFooter;
    }

    std::vector<Vec3> m_points;
    std::vector<std::int64_t> m_connectivity, m_offsets;
    std::vector<int> m_types;
    std::string m_pointData, m_cellData;
};

}  // namespace

void writeParticlesVtu(const engine::Simulation& sim, const std::vector<Vec3>& referencePositions,
                       const fs::path& path) {
    const engine::ParticleStore& ps = sim.particles();
    const std::size_t n = ps.size();
    if (!referencePositions.empty() && referencePositions.size() != n)
        throw std::invalid_argument(
            "writeParticlesVtu: " + std::to_string(referencePositions.size()) +
            " reference positions for " + std::to_string(n) + " particles");
    VtuWriter w;
    std::vector<Vec3> displacement(n, Vec3::Zero());
    std::vector<std::int64_t> ids(n);
    for (std::size_t p = 0; p < n; ++p) {
        w.addPoint(ps.position()[p]);
        w.addCell({static_cast<std::int64_t>(p)}, kVtkVertex);
        if (!referencePositions.empty()) displacement[p] = ps.position()[p] - referencePositions[p];
        ids[p] = ps.id()[p];
    }
    w.pointScalars("radius", ps.radius());
    w.pointVectors("displacement", displacement);
    w.pointIntegers("id", ids);
    writeAtomically(path, w.text());
}

void writeBondsVtu(const engine::Simulation& sim, const fs::path& path) {
    const engine::ParticleStore& ps = sim.particles();
    VtuWriter w;
    for (const Vec3& x : ps.position()) w.addPoint(x);
    std::vector<double> ratio, force;
    std::vector<std::int64_t> state, cause, ids;
    if (const engine::BondStore* bs = sim.bonds()) {
        // The failure log is keyed by stable bond id; the last record wins should a bond appear
        // twice.
        std::unordered_map<engine::BondId, engine::FailureCause> causeOf;
        for (const engine::BondFailure& f : sim.failures()) causeOf[f.bond] = f.cause;
        for (std::size_t b = 0; b < bs->size(); ++b) {
            const auto bi = static_cast<engine::BondIndex>(b);
            w.addCell({bs->i[b], bs->j[b]}, kVtkLine);
            ratio.push_back(bs->radius[b] / bs->radius0[b]);
            const bool active = bs->isActive(bi);
            state.push_back(active ? 0 : 1);
            if (active) {
                cause.push_back(kCauseActive);
            } else {
                const auto it = causeOf.find(bs->id[b]);
                cause.push_back(it == causeOf.end() ? kCauseUnknown
                                                    : static_cast<std::int64_t>(it->second));
            }
            ids.push_back(bs->id[b]);
            force.push_back(sim.bondLoads(bi).fn);
        }
    }
    w.cellScalars("diameter_ratio", ratio);
    w.cellIntegers("state", state);
    w.cellIntegers("cause", cause);
    w.cellIntegers("bond_id", ids);
    w.cellScalars("normal_force", force);
    writeAtomically(path, w.text());
}

void writeContactsVtu(const engine::Simulation& sim, const fs::path& path) {
    const auto& pos = sim.particles().position();
    VtuWriter w;
    std::vector<double> force;
    std::vector<std::int64_t> wall;
    std::vector<Vec3> shear;
    for (const engine::ContactRecord& c : sim.contactRecords()) {
        const auto first = static_cast<std::int64_t>(w.pointCount());
        w.addPoint(pos[c.i]);
        w.addPoint(c.wall < 0 ? pos[c.j] : c.point);
        w.addCell({first, first + 1}, kVtkLine);
        force.push_back(c.normalForce);
        wall.push_back(c.wall);
        shear.push_back(c.shearForce);
    }
    w.cellScalars("normal_force", force);
    w.cellIntegers("wall", wall);
    w.cellVectors("shear_force", shear);
    writeAtomically(path, w.text());
}

void PvdCollection::add(double time, const std::string& file) {
    if (!std::isfinite(time))
        throw std::invalid_argument("PvdCollection: non-finite time for '" + file + "'");
    if (file.empty()) throw std::invalid_argument("PvdCollection: empty file name");
    m_entries.push_back({time, file});
}

void PvdCollection::write(const fs::path& path) const {
    std::string s =
        "<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        "  <Collection>\n";
    for (const Entry& e : m_entries)
        s += "    <DataSet timestep=\"" + formatNumber(e.time) +
             "\" group=\"\" part=\"0\" file=\"" + xmlEscaped(e.file) + "\"/>\n";
    s += "  </Collection>\n</VTKFile>\n";
    writeAtomically(path, s);
}

ParaViewSeries::ParaViewSeries(fs::path dir, std::vector<Vec3> referencePositions)
    : m_dir(std::move(dir)), m_reference(std::move(referencePositions)) {
    fs::create_directories(m_dir);
}

void ParaViewSeries::write(const engine::Simulation& sim) {
    char index[32];
    std::snprintf(index, sizeof index, "%04zu", m_count);
    const std::string particles = std::string("particles_") + index + ".vtu";
    const std::string bonds = std::string("bonds_") + index + ".vtu";
    const std::string contacts = std::string("contacts_") + index + ".vtu";
    writeParticlesVtu(sim, m_reference, m_dir / particles);
    writeBondsVtu(sim, m_dir / bonds);
    writeContactsVtu(sim, m_dir / contacts);
    m_particles.add(sim.time(), particles);
    m_bonds.add(sim.time(), bonds);
    m_contacts.add(sim.time(), contacts);
    m_particles.write(m_dir / "particles.pvd");
    m_bonds.write(m_dir / "bonds.pvd");
    m_contacts.write(m_dir / "contacts.pvd");
    ++m_count;
}

}  // namespace agedem::scene
