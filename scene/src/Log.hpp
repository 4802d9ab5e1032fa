#pragma once
/// The scene library's logger, "scene": the default logger's sinks under the library's name,
/// at the global level (spdlog::set_level reaches it).

#include <spdlog/spdlog.h>

#include <memory>

namespace agedem::scene {

std::shared_ptr<spdlog::logger> logger();

}  // namespace agedem::scene
