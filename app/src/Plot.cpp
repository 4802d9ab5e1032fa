#include <agedem/app/Plot.hpp>
#include <agedem/scene/Output.hpp>

#include <spdlog/spdlog.h>

#include <unistd.h>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace agedem::app {

namespace fs = std::filesystem;

namespace {

std::string shellQuote(const std::string& s) {
    std::string out = "'";
    for (char c : s) {
        if (c == '\'') {
            out += "'\\''";
        } else {
            out += c;
        }
    }
    return out + "'";
}

std::string surfaceScript(const surface::SurfaceAnalysis& a, double step) {
    const surface::SurfaceAnalysisOptions& o = a.options;
    const double rms = a.roughness.rms;
    const double zc = a.upperCutLevel;
    const double lUm = o.size * 1e6;
    std::ostringstream s;
    s << "# Plots for `agedem surface` (run: gnuplot surface.gp in this directory)\n"
      << "set terminal pngcairo size 900,800 font 'Sans,12'\n"
      << "set datafile separator ','\n"
      << "\n# Height map (paper Fig. 6b), nm, with the nominal-contact crop circle\n"
      << "set output 'height_map.png'\n"
      << "set datafile separator whitespace\n"
      << "set title sprintf('Generated surface: RMS %.1f nm, H = " << o.hurst << ", seed " << o.seed
      << "', " << rms * 1e9 << ")\n"
      << "set xlabel 'x (um)'\nset ylabel 'y (um)'\nset cblabel 'h (nm)'\n"
      << "set size ratio -1\nset palette defined (0 '#1a2a6c', 0.5 '#f0e68c', 1 '#b21f1f')\n"
      << "set xrange [0:" << lUm << "]\nset yrange [0:" << lUm << "]\n"
      << "set object 1 circle at " << 0.5 * lUm << "," << 0.5 * lUm << " size "
      << a.cropRadius * 1e6 << " front fs empty border lc rgb 'white' lw 2\n"
      << "plot 'height_map.dat' matrix using (($1+0.5)*" << step * 1e6 << "):(($2+0.5)*"
      << step * 1e6 << "):3 with image notitle\n"
      << "unset object 1\nset size noratio\nunset xrange\nunset yrange\n"
      << "set datafile separator ','\n"
      << "\n# Radial PSD (paper Fig. 7a): full profile, upper 20 % profile and the model\n"
      << "set terminal pngcairo size 900,650 font 'Sans,12'\n"
      << "set output 'psd.png'\n"
      << "set title 'Radially averaged PSD (Jacobs convention)'\n"
      << "set logscale xy\nset format y '10^{%L}'\nset format x '10^{%L}'\n"
      << "set xlabel 'q (1/m)'\nset ylabel 'C (m^4)'\nset key bottom left\n"
      << "plot 'psd.csv' skip 1 using 1:2 with points pt 7 ps 0.8 lc rgb '#1f77b4' "
         "title 'generated (full profile)', \\\n"
      << "     'psd.csv' skip 1 using 1:4 with lines lw 2 lc rgb 'black' "
         "title 'model C(q), q_r = "
      << o.rolloff << " 1/m', \\\n"
      << "     'psd_upper20.csv' skip 1 using 1:2 with points pt 5 ps 0.7 lc rgb '#d62728' "
         "title 'upper 20 % profile (cut at "
      << zc * 1e9 << " nm)'\n"
      << "unset logscale\nset format x '%g'\nset format y '%g'\n"
      << "\n# Bearing-area curve (paper Fig. 7b)\n"
      << "set output 'bac.png'\n"
      << "set title 'Bearing-area (Abbott-Firestone) curve'\n"
      << "set xlabel 'fraction of area above z (%)'\nset ylabel 'z (nm)'\nset key top right\n"
      << "plot 'bac.csv' skip 1 using ($2*100):($1*1e9) with lines lw 2 lc rgb '#1f77b4' "
         "title 'generated', \\\n"
      << "     'bac.csv' skip 1 using ($3*100):($1*1e9) with lines lw 1 dt 2 lc rgb 'black' "
         "title 'Gaussian, same RMS'\n";
    return s.str();
}

}  // namespace

bool gnuplotAvailable() {
    const char* path = std::getenv("PATH");
    if (path == nullptr) return false;
    std::stringstream dirs(path);
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
        if (dir.empty()) continue;
        const fs::path candidate = fs::path(dir) / "gnuplot";
        if (::access(candidate.c_str(), X_OK) == 0) return true;
    }
    return false;
}

void plotComparison(const fs::path& outDir) {
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,600\nset output '" << (outDir / "comparison.png").string()
       << "'\nset datafile separator ','\nset logscale xy\nset xlabel 'wall time of the clock (s)'"
          "\nset ylabel 'max convergence error / final convergence'\nset key top right\n"
          "set title 'agedem: what accuracy costs in time'\n"
       << "plot '" << (outDir / "comparison.csv").string()
       << "' using ((strcol(1) eq 'event' && strstrt(strcol(2), 'redistribution') > 0) ? $3 : "
          "1/0):($6 > 0 ? $6 : 1e-6) with linespoints pt 7 title 'event clock, learned "
          "redistribution (eps ladder)', '' using ((strcol(1) eq 'event' && strstrt(strcol(2), "
          "'frozen') > 0) ? $3 : 1/0):($6 > 0 ? $6 : 1e-6) with linespoints pt 9 title 'event "
          "clock, frozen deformation (eps ladder)', '' using ((strcol(1) eq 'stepped' && "
          "strstrt(strcol(2), 'psc.fis') > 0) ? $3 : 1/0):6 with points pt 5 ps 1.5 title "
          "'stepped clock, PSC (psc.fis)', '' using ((strcol(1) eq 'stepped' && "
          "strstrt(strcol(2), 'psc.fis') == 0) ? $3 : 1/0):6 with points pt 4 ps 1.5 title "
          "'stepped clock, PSC step control + agedem relaxation'\n";
    scene::writeAtomically(outDir / "comparison.gp", gp.str());
    if (gnuplotAvailable()) {
        const std::string cmd = "gnuplot '" + (outDir / "comparison.gp").string() + "' 2>/dev/null";
        if (std::system(cmd.c_str()) != 0)
            spdlog::warn("compare: gnuplot failed; see comparison.gp");
    } else {
        spdlog::warn("compare: gnuplot not found; comparison.gp written, no picture");
    }
}

void writeSurfaceScript(const surface::SurfaceAnalysis& a, const fs::path& dir,
                        int heightMapStride) {
    const fs::path path = dir / "surface.gp";
    std::ofstream gp(path);
    if (!gp) throw std::runtime_error("cannot write " + path.string());
    gp.precision(10);
    gp << surfaceScript(a, heightMapStride * a.params.spacing());
}

bool drawSurfacePlots(const fs::path& dir) {
    if (!gnuplotAvailable()) {
        std::cerr << "warning: gnuplot not on PATH; wrote CSVs and "
                  << (dir / "surface.gp").string() << " (run it later for the PNGs)\n";
        return false;
    }
    const std::string cmd =
        "cd " + shellQuote(dir.string()) + " && gnuplot surface.gp > gnuplot.log 2>&1";
    const bool plotted = std::system(cmd.c_str()) == 0;
    if (!plotted) {
        std::cerr << "warning: gnuplot failed (see " << (dir / "gnuplot.log").string()
                  << "); CSVs and surface.gp written\n";
    }
    return plotted;
}

}  // namespace agedem::app
