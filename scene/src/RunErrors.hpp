#pragma once
// Private to agedem_scene: which exceptions out of a run are the run's own result, to be kept
// (kept runs, sweep rows), and which are accidents of this call, after which nothing is kept.

#include <agedem/scene/ScenarioSpec.hpp>

#include <exception>
#include <stdexcept>

namespace agedem::scene::detail {

/// A rejected value or an engine parameter error (engine::ParameterError is an
/// std::invalid_argument) throws again when the run runs again; a full disk or an
/// interruption does not.
inline bool recursOnRerun(const std::exception& e) {
    return dynamic_cast<const std::invalid_argument*>(&e) != nullptr ||
           dynamic_cast<const ScenarioError*>(&e) != nullptr;
}

}  // namespace agedem::scene::detail
