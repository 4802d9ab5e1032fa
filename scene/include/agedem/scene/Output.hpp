#pragma once
/// How the scene library writes its output files.

#include <filesystem>
#include <string>

namespace agedem::scene {

/// Writes `text` to path atomically: a temporary sibling, then rename (POSIX rename replaces),
/// so a crash never leaves a half-written file. Throws std::runtime_error when it cannot write.
void writeAtomically(const std::filesystem::path& path, const std::string& text);

/// Creates dir (and parents) and proves it writable with a probe file that is removed again;
/// throws ScenarioError "DIR: output directory is not writable (...)" otherwise. Called before
/// any long work starts; touches no existing file.
void ensureWritableDirectory(const std::filesystem::path& dir);

/// A number as the output files write it (10 significant digits).
std::string formatNumber(double v);

/// A CSV cell: as is, or quoted (inner quotes doubled, line breaks as spaces) when it holds a
/// comma, a quote or a line break.
std::string csvCell(const std::string& s);

}  // namespace agedem::scene
