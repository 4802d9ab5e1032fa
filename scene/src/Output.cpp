#include <agedem/scene/Output.hpp>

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

std::string formatNumber(double v) {
    std::ostringstream os;
    os << std::setprecision(10) << v;
    return os.str();
}

}  // namespace agedem::scene
