#include "agedem/surface/SurfaceCommand.hpp"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "agedem/surface/PowerSpectrum.hpp"
#include "agedem/surface/Statistics.hpp"
#include "agedem/surface/SurfaceGenerator.hpp"

namespace agedem::surface {

namespace {

namespace fs = std::filesystem;

/// Largest side of the plotted height matrix; bigger grids are subsampled (every k-th sample)
/// so the PNG and the .dat stay small.
constexpr int kPlotSide = 512;

std::ofstream openOut(const fs::path& path) {
    std::ofstream out(path);
    if (!out) throw std::runtime_error("cannot write " + path.string());
    out.precision(10);
    return out;
}

bool onPath(const std::string& exe) {
    const char* path = std::getenv("PATH");
    if (path == nullptr) return false;
    std::stringstream dirs(path);
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
        if (dir.empty()) continue;
        const fs::path candidate = fs::path(dir) / exe;
        if (::access(candidate.c_str(), X_OK) == 0) return true;
    }
    return false;
}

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

void writePsdCsv(const fs::path& path, const RadialPsd& psd, const SelfAffinePsd* model) {
    std::ofstream out = openOut(path);
    out << "q_per_m,psd_m4,modes" << (model != nullptr ? ",model_psd_m4" : "") << "\n";
    for (std::size_t i = 0; i < psd.q.size(); ++i) {
        out << psd.q[i] << "," << psd.psd[i] << "," << psd.modes[i];
        if (model != nullptr) out << "," << model->value(psd.q[i]);
        out << "\n";
    }
}

std::string gnuplotScript(const SurfaceCommandOptions& o, double cropRadius, double step,
                          double rms, double zc) {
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
      << "set object 1 circle at " << 0.5 * lUm << "," << 0.5 * lUm << " size " << cropRadius * 1e6
      << " front fs empty border lc rgb 'white' lw 2\n"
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

int run(const SurfaceCommandOptions& o) {
    PsdParameters p;
    p.hurst = o.hurst;
    p.rollOff = o.rolloff;
    p.shortCutoff = o.qs;
    p.rmsHeight = o.rms;
    p.size = o.size;
    p.grid = o.grid;
    p.validate();
    const double cropRadius = o.cropRadius > 0.0 ? o.cropRadius : 0.5 * o.size;
    if (o.cropRadius < 0.0) {
        throw std::invalid_argument("surface.crop_radius: must be >= 0 (m; 0 = L/2), got " +
                                    std::to_string(o.cropRadius));
    }
    const fs::path dir(o.outDir);
    fs::create_directories(dir);

    const SurfaceGenerator gen(p);
    HeightMap h = gen.generate(o.seed);
    const double centre = 0.5 * o.size;
    double cropScale = 1.0;
    if (o.rmsTarget == RmsTarget::Crop)
        cropScale = matchCropRms(h, centre, centre, cropRadius, o.rms);

    const RoughnessMeasures r = roughness(h);
    const PowerSpectrum spec(h);
    SpectrumWindow fitWindow;
    fitWindow.qMin = 1.5 * p.rollOff;
    fitWindow.qMax = 0.7 * gen.psd().shortCutoff();
    nlohmann::json fitJson;
    try {
        const PsdFit fit = spec.fit(fitWindow);
        fitJson = {{"hurst", fit.hurst}, {"c0", fit.c0}, {"modes", fit.modes}};
    } catch (const std::invalid_argument&) {
        fitJson = nullptr;  // window too narrow on a tiny grid
    }
    // The generated field has no power above q_s (only FFT round-off, ~1e-30 of the plateau),
    // so its PSD is reported up to the realised cutoff; the clipped upper-20 % profile does
    // have power there (clipping creates harmonics) and is reported up to the grid corner.
    SpectrumWindow psdWindow;
    psdWindow.qMax = gen.psd().realisedShortCutoff() * (1.0 + 1e-9);
    const RadialPsd radial = spec.radial(o.psdBins, psdWindow);
    double zc = 0.0;
    const HeightMap upper = upperProfile(h, 0.2, &zc);
    const PowerSpectrum upperSpec(upper);
    const RadialPsd upperRadial = upperSpec.radial(o.psdBins);
    const BearingAreaCurve bac = bearingAreaCurve(h, o.bacLevels);
    const CropStatistics crop = cropStatistics(h, centre, centre, cropRadius);

    writePsdCsv(dir / "psd.csv", radial, &gen.psd());
    writePsdCsv(dir / "psd_upper20.csv", upperRadial, nullptr);
    {
        std::ofstream out = openOut(dir / "bac.csv");
        out << "z_m,fraction_above,gaussian_fraction_above\n";
        for (std::size_t i = 0; i < bac.z.size(); ++i) {
            const double g = 0.5 * std::erfc((bac.z[i] - r.mean) / (r.rms * std::sqrt(2.0)));
            out << bac.z[i] << "," << bac.fractionAbove[i] << "," << g << "\n";
        }
    }
    const int stride = std::max(1, (o.grid + kPlotSide - 1) / kPlotSide);
    {
        // gnuplot `matrix` layout: one row per y, heights in nm.
        std::ofstream out = openOut(dir / "height_map.dat");
        out.precision(6);
        for (int iy = 0; iy < o.grid; iy += stride) {
            for (int ix = 0; ix < o.grid; ix += stride) {
                out << (ix > 0 ? " " : "") << h.at(ix, iy) * 1e9;
            }
            out << "\n";
        }
    }
    const double qL = 2.0 * std::numbers::pi / o.size;
    nlohmann::json j;
    j["psd_convention"] = "Jacobs, Junge & Pastewka 2017: h~ = l^2 sum h e^{-iqx}, C = |h~|^2/A";
    j["grid"] = o.grid;
    j["seed"] = o.seed;
    j["size_m"] = o.size;
    j["spacing_m"] = p.spacing();
    j["hurst_target"] = o.hurst;
    j["hurst_fit"] = fitJson.is_null() ? nlohmann::json(nullptr) : fitJson["hurst"];
    j["fit_window_per_m"] = {fitWindow.qMin, fitWindow.qMax};
    j["c0"] = gen.psd().c0() * cropScale * cropScale;
    j["c0_units"] = "m^(2-2H)";
    j["c0_fit"] = fitJson.is_null() ? nlohmann::json(nullptr) : fitJson["c0"];
    j["rolloff_per_m"] = o.rolloff;
    j["qs_per_m"] = gen.psd().shortCutoff();
    j["qs_realised_per_m"] = gen.psd().realisedShortCutoff();
    j["qs_default_is_nyquist"] = (o.qs == 0.0);
    j["nyquist_per_m"] = p.nyquist();
    j["rms_target_m"] = o.rms;
    j["rms_target_applies_to"] = o.rmsTarget == RmsTarget::Crop ? "crop" : "periodic_field";
    j["rms_m"] = r.rms;
    j["rms_closed_form_m"] = std::sqrt(gen.psd().continuumVariance(qL)) * cropScale;
    j["mean_m"] = r.mean;
    j["min_m"] = r.min;
    j["max_m"] = r.max;
    j["skewness"] = r.skewness;
    j["kurtosis"] = r.kurtosis;
    j["rms_slope"] = r.rmsSlope;
    j["rms_slope_spectral"] = std::sqrt(spec.meanSquareSlope());
    j["rms_laplacian_per_m"] = r.rmsLaplacian;
    j["rms_curvature_per_m"] = r.rmsCurvature();
    j["upper20"] = {{"rule", "h_u = max(h, z_c) - z_c, z_c = level with 20 % of the area above"},
                    {"cut_level_m", zc},
                    {"cut_level_over_rms", zc / r.rms}};
    j["crop"] = {{"centre_m", {centre, centre}},
                 {"radius_m", crop.radius},
                 {"samples", crop.samples},
                 {"mean_m", crop.mean},
                 {"rms_m", crop.rms},
                 {"rms_about_datum_m", crop.rmsAboutDatum},
                 {"skewness", crop.skewness},
                 {"min_m", crop.min},
                 {"max_m", crop.max}};
    j["files"] = {"psd.csv", "psd_upper20.csv", "bac.csv", "height_map.dat", "surface.gp"};

    {
        std::ofstream gp = openOut(dir / "surface.gp");
        gp << gnuplotScript(o, cropRadius, stride * p.spacing(), r.rms, zc);
    }
    bool plotted = false;
    if (o.plots) {
        if (onPath("gnuplot")) {
            const std::string cmd =
                "cd " + shellQuote(dir.string()) + " && gnuplot surface.gp > gnuplot.log 2>&1";
            plotted = std::system(cmd.c_str()) == 0;
            if (!plotted) {
                std::cerr << "warning: gnuplot failed (see " << (dir / "gnuplot.log").string()
                          << "); CSVs and surface.gp written\n";
            }
        } else {
            std::cerr << "warning: gnuplot not on PATH; wrote CSVs and "
                      << (dir / "surface.gp").string() << " (run it later for the PNGs)\n";
        }
    }
    if (plotted) {
        for (const char* png : {"height_map.png", "psd.png", "bac.png"}) j["files"].push_back(png);
    }
    {
        std::ofstream out = openOut(dir / "surface_stats.json");
        out << j.dump(2) << "\n";
    }
    std::cout << "surface: grid " << o.grid << ", seed " << o.seed << ", rms " << r.rms * 1e9
              << " nm (target " << o.rms * 1e9 << " nm), hurst_fit "
              << (fitJson.is_null() ? std::string("n/a")
                                    : std::to_string(fitJson["hurst"].get<double>()))
              << ", crop rms " << crop.rms * 1e9 << " nm -> " << dir.string() << "\n";
    return 0;
}

}  // namespace

int runSurfaceCommand(const SurfaceCommandOptions& options) {
    try {
        return run(options);
    } catch (const std::invalid_argument& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 1;
    }
}

}  // namespace agedem::surface
