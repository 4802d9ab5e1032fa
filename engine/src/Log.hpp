#pragma once
/// The engine's named logger (not installed): every engine message goes through engineLog(),
/// so that an application can route or silence the engine on its own ("engine" in spdlog).

#include <spdlog/spdlog.h>

namespace agedem::engine::detail {

/// The "engine" logger, created on first use with the default logger's sinks and the global
/// level (so `agedem --log debug` reaches it), or the one the application registered first.
spdlog::logger& engineLog();

}  // namespace agedem::engine::detail
