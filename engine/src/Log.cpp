#include "Log.hpp"

#include <memory>

namespace agedem::engine::detail {

namespace {

std::shared_ptr<spdlog::logger> findOrCreate() {
    if (auto existing = spdlog::get("engine")) return existing;
    auto created =
        std::make_shared<spdlog::logger>("engine", spdlog::default_logger()->sinks().begin(),
                                         spdlog::default_logger()->sinks().end());
    try {
        // initialize_logger (not register_logger) applies the global level.
        spdlog::initialize_logger(created);
    } catch (const spdlog::spdlog_ex&) {
        // Registered elsewhere between get() and here.
        if (auto existing = spdlog::get("engine")) return existing;
    }
    return created;
}

}  // namespace

spdlog::logger& engineLog() {
    static const std::shared_ptr<spdlog::logger> logger = findOrCreate();  // thread-safe init
    return *logger;
}

}  // namespace agedem::engine::detail
