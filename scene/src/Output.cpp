#include <agedem/scene/Output.hpp>
#include <agedem/scene/ScenarioSpec.hpp>

#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace agedem::scene {

namespace fs = std::filesystem;

void writeAtomically(const fs::path& path, const std::string& text) {
    const fs::path tmp = path.string() + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) throw std::runtime_error(tmp.string() + ": cannot write");
        f << text;
        if (!f) throw std::runtime_error(tmp.string() + ": write failed");
    }
    fs::rename(tmp, path);
}

void ensureWritableDirectory(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    const fs::path probe = dir / ".agedem-write-probe";
    {
        std::ofstream f(probe, std::ios::binary | std::ios::trunc);
        if (!ec && f) f << "probe";
        if (ec || !f)
            throw ScenarioError(dir.string() + ": output directory is not writable" +
                                (ec ? " (" + ec.message() + ")" : std::string()));
    }
    fs::remove(probe, ec);
}

std::string formatNumber(double v) {
    std::ostringstream os;
    os << std::setprecision(10) << v;
    return os.str();
}

std::string csvCell(const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) {
        if (c == '"') out += '"';
        out += (c == '\n' || c == '\r') ? ' ' : c;
    }
    return out + "\"";
}

}  // namespace agedem::scene
