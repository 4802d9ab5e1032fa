#include <agedem/app/Arguments.hpp>

#include <cstddef>

namespace agedem::app {

std::vector<std::string> expandSceneShortcut(std::vector<std::string> args) {
    for (std::size_t k = 1; k < args.size(); ++k) {
        const std::string& a = args[k];
        if (a == kLogOption) {  // its value is the next argument
            ++k;
            continue;
        }
        if (a.starts_with("-")) continue;  // --log=LEVEL, --help, ...
        if (a.size() > 5 && a.ends_with(".toml"))
            args.insert(args.begin() + static_cast<std::ptrdiff_t>(k), "run");
        break;
    }
    return args;
}

}  // namespace agedem::app
