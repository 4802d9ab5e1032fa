#include "ExitCodes.hpp"

#include <agedem/app/Commands.hpp>
#include <agedem/app/Plot.hpp>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace agedem::app {

namespace {

/// Largest side of the plotted height matrix; bigger grids are subsampled (every k-th sample)
/// so the PNG and the .dat stay small.
constexpr int kPlotSide = 512;

}  // namespace

int runSurfaceCommand(const SurfaceCommandOptions& o) {
    return exitCodeOf("", [&] {
        const surface::SurfaceAnalysis a = surface::analyseSurface(o);
        const std::filesystem::path dir(o.outDir);
        std::filesystem::create_directories(dir);
        const int stride = std::max(1, (o.grid + kPlotSide - 1) / kPlotSide);
        surface::writeSurfaceData(a, dir, stride);
        writeSurfaceScript(a, dir, stride);
        std::vector<std::string> files = {"psd.csv", "psd_upper20.csv", "bac.csv", "height_map.dat",
                                          "surface.gp"};
        if (o.plots && drawSurfacePlots(dir))
            for (const char* png : {"height_map.png", "psd.png", "bac.png"}) files.push_back(png);
        surface::writeSurfaceStats(a, dir / "surface_stats.json", files);
        std::cout << "surface: grid " << o.grid << ", seed " << o.seed << ", rms "
                  << a.roughness.rms * 1e9 << " nm (target " << o.rms * 1e9 << " nm), hurst_fit "
                  << (a.fit ? std::to_string(a.fit->hurst) : std::string("n/a")) << ", crop rms "
                  << a.crop.rms * 1e9 << " nm -> " << dir.string() << "\n";
        return 0;
    });
}

}  // namespace agedem::app
