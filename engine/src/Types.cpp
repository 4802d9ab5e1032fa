#include <agedem/engine/Types.hpp>

#include <cmath>
#include <sstream>

namespace agedem::engine {

namespace {
[[noreturn]] void fail(const std::string& name, const char* what, double value) {
    std::ostringstream os;
    os << name << ": " << what << ", got " << value;
    throw ParameterError(os.str());
}
}  // namespace

void requirePositive(const std::string& name, double value) {
    if (!(value > 0.0) || !std::isfinite(value)) fail(name, "must be > 0 and finite", value);
}
void requireNonNegative(const std::string& name, double value) {
    if (!(value >= 0.0) || !std::isfinite(value)) fail(name, "must be >= 0 and finite", value);
}
void requireFinite(const std::string& name, double value) {
    if (!std::isfinite(value)) fail(name, "must be finite", value);
}

}  // namespace agedem::engine
