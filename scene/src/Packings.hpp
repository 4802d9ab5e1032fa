#pragma once
/// Where scenes and the bench keep cached packings (engine/PackingCache.hpp). Not installed.

#include <string>

namespace agedem::scene {

/// The packing cache directory: fromScene when set, else the environment variable
/// AGEDEM_PACKING_CACHE, else "" (packings are generated every time).
std::string packingCacheDir(const std::string& fromScene);

}  // namespace agedem::scene
