#include "Log.hpp"

namespace agedem::surface {

std::shared_ptr<spdlog::logger> logger() {
    static const std::shared_ptr<spdlog::logger> log = [] {
        if (auto existing = spdlog::get("surface")) return existing;
        auto made = spdlog::default_logger()->clone("surface");
        spdlog::initialize_logger(made);  // registers it and applies the global level
        return made;
    }();
    return log;
}

}  // namespace agedem::surface
