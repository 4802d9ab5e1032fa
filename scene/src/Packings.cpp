#include "Packings.hpp"

#include <cstdlib>

namespace agedem::scene {

std::string packingCacheDir(const std::string& fromScene) {
    if (!fromScene.empty()) return fromScene;
    const char* env = std::getenv("AGEDEM_PACKING_CACHE");
    return env ? std::string(env) : std::string();
}

}  // namespace agedem::scene
