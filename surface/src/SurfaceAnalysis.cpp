#include <agedem/surface/SurfaceAnalysis.hpp>
#include <agedem/surface/SurfaceGenerator.hpp>

#include "Log.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>

namespace agedem::surface {

namespace {

namespace fs = std::filesystem;

std::ofstream openOut(const fs::path& path) {
    std::ofstream out(path);
    if (!out) throw std::runtime_error("cannot write " + path.string());
    out.precision(10);
    return out;
}

void writePsdCsv(const fs::path& path, const RadialPsd& psd, const std::vector<double>* model) {
    std::ofstream out = openOut(path);
    out << "q_per_m,psd_m4,modes" << (model != nullptr ? ",model_psd_m4" : "") << "\n";
    for (std::size_t i = 0; i < psd.q.size(); ++i) {
        out << psd.q[i] << "," << psd.psd[i] << "," << psd.modes[i];
        if (model != nullptr) out << "," << (*model)[i];
        out << "\n";
    }
}

}  // namespace

SurfaceAnalysis analyseSurface(const SurfaceAnalysisOptions& o) {
    SurfaceAnalysis a;
    a.options = o;
    PsdParameters& p = a.params;
    p.hurst = o.hurst;
    p.rollOff = o.rolloff;
    p.shortCutoff = o.qs;
    p.rmsHeight = o.rms;
    p.size = o.size;
    p.grid = o.grid;
    p.validate();
    a.cropRadius = o.cropRadius > 0.0 ? o.cropRadius : 0.5 * o.size;
    if (o.cropRadius < 0.0) {
        throw std::invalid_argument("surface.crop_radius: must be >= 0 (m; 0 = L/2), got " +
                                    std::to_string(o.cropRadius));
    }

    const SurfaceGenerator gen(p);
    a.height = gen.generate(o.seed);
    HeightMap& h = a.height;
    const double centre = 0.5 * o.size;
    a.cropCentre = centre;
    if (o.rmsTarget == RmsTarget::Crop)
        a.cropScale = matchCropRms(h, centre, centre, a.cropRadius, o.rms);

    a.roughness = roughness(h);
    const PowerSpectrum spec(h);
    a.fitWindow.qMin = 1.5 * p.rollOff;
    a.fitWindow.qMax = 0.7 * gen.psd().shortCutoff();
    try {
        a.fit = spec.fit(a.fitWindow);
    } catch (const std::invalid_argument&) {
        a.fit.reset();  // window too narrow on a tiny grid
        logger()->debug(
            "surface: PSD fit window [{:.3g}, {:.3g}] 1/m too narrow on a {}^2 grid; "
            "no hurst_fit",
            a.fitWindow.qMin, a.fitWindow.qMax, o.grid);
    }
    // The generated field has no power above q_s (only FFT round-off, ~1e-30 of the plateau),
    // so its PSD is reported up to the realised cutoff; the clipped upper-20 % profile does
    // have power there (clipping creates harmonics) and is reported up to the grid corner.
    SpectrumWindow psdWindow;
    psdWindow.qMax = gen.psd().realisedShortCutoff() * (1.0 + 1e-9);
    a.radial = spec.radial(o.psdBins, psdWindow);
    for (double q : a.radial.q) a.radialModel.push_back(gen.psd().value(q));
    const HeightMap upper = upperProfile(h, 0.2, &a.upperCutLevel);
    const PowerSpectrum upperSpec(upper);
    a.upperRadial = upperSpec.radial(o.psdBins);
    a.bac = bearingAreaCurve(h, o.bacLevels);
    a.crop = cropStatistics(h, centre, centre, a.cropRadius);

    const double qL = 2.0 * std::numbers::pi / o.size;
    a.c0 = gen.psd().c0() * a.cropScale * a.cropScale;
    a.shortCutoff = gen.psd().shortCutoff();
    a.realisedShortCutoff = gen.psd().realisedShortCutoff();
    a.rmsClosedForm = std::sqrt(gen.psd().continuumVariance(qL)) * a.cropScale;
    a.rmsSlopeSpectral = std::sqrt(spec.meanSquareSlope());
    return a;
}

void writeSurfaceData(const SurfaceAnalysis& a, const fs::path& dir, int heightMapStride) {
    writePsdCsv(dir / "psd.csv", a.radial, &a.radialModel);
    writePsdCsv(dir / "psd_upper20.csv", a.upperRadial, nullptr);
    {
        const RoughnessMeasures& r = a.roughness;
        const BearingAreaCurve& bac = a.bac;
        std::ofstream out = openOut(dir / "bac.csv");
        out << "z_m,fraction_above,gaussian_fraction_above\n";
        for (std::size_t i = 0; i < bac.z.size(); ++i) {
            const double g = 0.5 * std::erfc((bac.z[i] - r.mean) / (r.rms * std::sqrt(2.0)));
            out << bac.z[i] << "," << bac.fractionAbove[i] << "," << g << "\n";
        }
    }
    {
        // gnuplot `matrix` layout: one row per y, heights in nm.
        const int grid = a.options.grid;
        std::ofstream out = openOut(dir / "height_map.dat");
        out.precision(6);
        for (int iy = 0; iy < grid; iy += heightMapStride) {
            for (int ix = 0; ix < grid; ix += heightMapStride) {
                out << (ix > 0 ? " " : "") << a.height.at(ix, iy) * 1e9;
            }
            out << "\n";
        }
    }
}

void writeSurfaceStats(const SurfaceAnalysis& a, const fs::path& file,
                       const std::vector<std::string>& files) {
    const SurfaceAnalysisOptions& o = a.options;
    const RoughnessMeasures& r = a.roughness;
    const CropStatistics& crop = a.crop;
    const double centre = a.cropCentre;
    nlohmann::json fitJson;
    if (a.fit) fitJson = {{"hurst", a.fit->hurst}, {"c0", a.fit->c0}, {"modes", a.fit->modes}};
    nlohmann::json j;
    j["psd_convention"] = "Jacobs, Junge & Pastewka 2017: h~ = l^2 sum h e^{-iqx}, C = |h~|^2/A";
    j["grid"] = o.grid;
    j["seed"] = o.seed;
    j["size_m"] = o.size;
    j["spacing_m"] = a.params.spacing();
    j["hurst_target"] = o.hurst;
    j["hurst_fit"] = fitJson.is_null() ? nlohmann::json(nullptr) : fitJson["hurst"];
    j["fit_window_per_m"] = {a.fitWindow.qMin, a.fitWindow.qMax};
    j["c0"] = a.c0;
    j["c0_units"] = "m^(2-2H)";
    j["c0_fit"] = fitJson.is_null() ? nlohmann::json(nullptr) : fitJson["c0"];
    j["rolloff_per_m"] = o.rolloff;
    j["qs_per_m"] = a.shortCutoff;
    j["qs_realised_per_m"] = a.realisedShortCutoff;
    j["qs_default_is_nyquist"] = (o.qs == 0.0);
    j["nyquist_per_m"] = a.params.nyquist();
    j["rms_target_m"] = o.rms;
    j["rms_target_applies_to"] = o.rmsTarget == RmsTarget::Crop ? "crop" : "periodic_field";
    j["rms_m"] = r.rms;
    j["rms_closed_form_m"] = a.rmsClosedForm;
    j["mean_m"] = r.mean;
    j["min_m"] = r.min;
    j["max_m"] = r.max;
    j["skewness"] = r.skewness;
    j["kurtosis"] = r.kurtosis;
    j["rms_slope"] = r.rmsSlope;
    j["rms_slope_spectral"] = a.rmsSlopeSpectral;
    j["rms_laplacian_per_m"] = r.rmsLaplacian;
    j["rms_curvature_per_m"] = r.rmsCurvature();
    j["upper20"] = {{"rule", "h_u = max(h, z_c) - z_c, z_c = level with 20 % of the area above"},
                    {"cut_level_m", a.upperCutLevel},
                    {"cut_level_over_rms", a.upperCutLevel / r.rms}};
    j["crop"] = {{"centre_m", {centre, centre}},
                 {"radius_m", crop.radius},
                 {"samples", crop.samples},
                 {"mean_m", crop.mean},
                 {"rms_m", crop.rms},
                 {"rms_about_datum_m", crop.rmsAboutDatum},
                 {"skewness", crop.skewness},
                 {"min_m", crop.min},
                 {"max_m", crop.max}};
    j["files"] = files;
    std::ofstream out = openOut(file);
    out << j.dump(2) << "\n";
}

}  // namespace agedem::surface
