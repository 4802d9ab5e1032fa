#include "Log.hpp"

namespace agedem::scene {

std::shared_ptr<spdlog::logger> logger() {
    static const std::shared_ptr<spdlog::logger> log = [] {
        if (auto existing = spdlog::get("scene")) return existing;
        auto made = spdlog::default_logger()->clone("scene");
        spdlog::initialize_logger(made);  // registers it and applies the global level
        return made;
    }();
    return log;
}

}  // namespace agedem::scene
