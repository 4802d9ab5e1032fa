#include "ExitCodes.hpp"

#include <agedem/scene/Compare.hpp>
#include <agedem/scene/ScenarioSpec.hpp>

#include <exception>
#include <iostream>
#include <stdexcept>

namespace agedem::app {

int exitCodeOf(const std::string& context, const std::function<int()>& body) {
    const std::string prefix = "agedem: " + (context.empty() ? "" : context + ": ");
    try {
        return body();
    } catch (const scene::ScenarioError& e) {
        std::cerr << "agedem: " << e.what() << "\n";
        return 2;
    } catch (const std::invalid_argument& e) {
        std::cerr << prefix << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {  // scene::RunFailed included
        std::cerr << prefix << e.what() << "\n";
        return 1;
    }
}

}  // namespace agedem::app
