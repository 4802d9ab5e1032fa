#include <agedem/engine/Types.hpp>

#include <cmath>
#include <sstream>

namespace agedem::engine {

namespace {
template <typename T>
std::string message(std::string_view name, std::string_view what, T value) {
    std::ostringstream os;
    os << name << ": " << what << ", got " << value;
    return os.str();
}
}  // namespace

std::string rejection(std::string_view name, std::string_view what, double value) {
    return message(name, what, value);
}
std::string rejection(std::string_view name, std::string_view what, std::int64_t value) {
    return message(name, what, value);
}

void require(bool ok, std::string_view name, std::string_view what, double value) {
    if (!ok) throw ParameterError(rejection(name, what, value));
}

void requirePositive(const std::string& name, double value) {
    require(value > 0.0 && std::isfinite(value), name, "must be > 0 and finite", value);
}
void requireNonNegative(const std::string& name, double value) {
    require(value >= 0.0 && std::isfinite(value), name, "must be >= 0 and finite", value);
}
void requireFinite(const std::string& name, double value) {
    require(std::isfinite(value), name, "must be finite", value);
}

}  // namespace agedem::engine
