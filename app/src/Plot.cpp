#include <agedem/app/Plot.hpp>
#include <agedem/scene/Output.hpp>

#include <spdlog/spdlog.h>

#include <unistd.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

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

// ---- figure pictures (docs/outputs.md, "Pictures") ----

/// A small CSV: header names and rows of trimmed cells; '#' lines and blank lines skipped.
struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;

    /// Index of a header name, or -1.
    int column(const std::string& name) const {
        const auto it = std::find(header.begin(), header.end(), name);
        return it == header.end() ? -1 : static_cast<int>(it - header.begin());
    }
};

std::string trimmed(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return "";
    const auto e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}

std::vector<std::string> cells(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) out.push_back(trimmed(cell));
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
}

Csv readCsv(const fs::path& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path.string() + ": cannot read");
    Csv csv;
    std::string line;
    bool haveHeader = false;
    while (std::getline(in, line)) {
        const std::string t = trimmed(line);
        if (t.empty() || t.front() == '#') continue;
        if (!haveHeader) {
            csv.header = cells(t);
            haveHeader = true;
        } else {
            csv.rows.push_back(cells(t));
        }
    }
    if (!haveHeader) throw std::runtime_error(path.string() + ": no header line");
    return csv;
}

int requireColumn(const Csv& csv, const std::string& name, const fs::path& path) {
    const int c = csv.column(name);
    if (c < 0) throw std::runtime_error(path.string() + ": no column '" + name + "'");
    return c;
}

double cellNumber(const std::vector<std::string>& row, int c, const fs::path& path) {
    const std::string cell = c < static_cast<int>(row.size()) ? row[c] : "";
    try {
        std::size_t used = 0;
        const double v = std::stod(cell, &used);
        if (used == cell.size()) return v;
    } catch (const std::exception&) {
    }
    throw std::runtime_error(path.string() + ": '" + cell + "' is not a number");
}

/// A string as a gnuplot single-quoted literal ('' stands for one quote).
std::string gpString(const std::string& s) {
    std::string out = "'";
    for (char c : s) {
        out += c;
        if (c == '\'') out += '\'';
    }
    return out + "'";
}

std::string num(double v) {
    return scene::formatNumber(v);
}

/// A number for a label: `digits` significant digits.
std::string label(double v, int digits = 3) {
    std::ostringstream os;
    os.precision(digits);
    os << v;
    return os.str();
}

/// Runs `script` (in dir) with gnuplot, output in its .log sibling; true when it succeeded.
bool runGnuplot(const fs::path& dir, const std::string& script) {
    const std::string log = fs::path(script).replace_extension(".log").string();
    if (!gnuplotAvailable()) {
        spdlog::warn("gnuplot not found; {} written, no picture", (dir / script).string());
        return false;
    }
    const std::string cmd = "cd " + shellQuote(dir.string()) + " && gnuplot " + shellQuote(script) +
                            " > " + shellQuote(log) + " 2>&1";
    if (std::system(cmd.c_str()) != 0) {
        spdlog::warn("gnuplot failed on {} (see {})", (dir / script).string(),
                     (dir / log).string());
        return false;
    }
    return true;
}

/// A range of plot coordinates (um) grown by the points seen; a fallback when none were.
struct Extent {
    double lo[2] = {std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity()};
    double hi[2] = {-std::numeric_limits<double>::infinity(),
                    -std::numeric_limits<double>::infinity()};
    void add(double x, double y) {
        lo[0] = std::min(lo[0], x);
        hi[0] = std::max(hi[0], x);
        lo[1] = std::min(lo[1], y);
        hi[1] = std::max(hi[1], y);
    }
    bool empty() const { return !(lo[0] <= hi[0]); }
    double span() const { return empty() ? 2.0 : std::max({hi[0] - lo[0], hi[1] - lo[1], 1e-12}); }
    /// "set xrange [..]\nset yrange [..]\n", a square window padded by `pad` x span.
    std::string ranges(double pad) const {
        const double s = span();
        const double cx = empty() ? 0.0 : 0.5 * (lo[0] + hi[0]);
        const double cy = empty() ? 0.0 : 0.5 * (lo[1] + hi[1]);
        const double h = (0.5 + pad) * s;
        return "set xrange [" + num(cx - h) + ":" + num(cx + h) + "]\nset yrange [" + num(cy - h) +
               ":" + num(cy + h) + "]\n";
    }
};

constexpr double kUm = 1e6;  // plots draw lengths in micrometres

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
          "'stepped clock, PSC step control + agedem relaxation', '' using (strcol(1) eq 'relax' ? "
          "$3 : 1/0):($6 > 0 ? $6 : 1e-6) with points pt 13 ps 1.5 title 'reference clock at "
          "looser equilibrium tolerances (relaxation ladder)'\n";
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

std::vector<MeasuredConvergence> readMeasuredConvergence(const fs::path& csvPath,
                                                         const std::string& test) {
    const Csv csv = readCsv(csvPath);
    const int testCol = requireColumn(csv, "test", csvPath);
    const std::array<std::pair<const char*, double>, 3> points = {
        {{"convergence_1d_nm", 1.0}, {"convergence_5d_nm", 5.0}, {"convergence_20d_nm", 20.0}}};
    for (const auto& row : csv.rows) {
        if (testCol >= static_cast<int>(row.size()) || row[testCol] != test) continue;
        std::vector<MeasuredConvergence> out;
        for (const auto& [name, days] : points) {
            const int c = requireColumn(csv, name, csvPath);
            // An empty cell is a withheld measurement (the model predicts it): no point.
            if (c >= static_cast<int>(row.size()) || row[c].empty()) continue;
            out.push_back({days, cellNumber(row, c, csvPath)});
        }
        return out;
    }
    throw std::runtime_error(csvPath.string() + ": no test '" + test + "'");
}

bool plotGrainConvergence(const fs::path& dir, const fs::path& measuredCsv,
                          const std::string& testLetter) {
    const fs::path conv = dir / "convergence.csv";
    const Csv model = readCsv(conv);
    requireColumn(model, "time_s", conv);
    requireColumn(model, "grain_nm", conv);
    std::vector<MeasuredConvergence> measured;
    if (!measuredCsv.empty()) {
        measured = readMeasuredConvergence(measuredCsv, testLetter);
        std::string m = "time_days,convergence_nm\n";
        for (const auto& p : measured) m += num(p.days) + "," + num(p.nm) + "\n";
        scene::writeAtomically(dir / "grain_measured.csv", m);
    }
    // Days on a log axis: t = 0 (the load application) has no place on it.
    const std::string t = "(column('time_s') > 0 ? column('time_s')/86400.0 : 1/0)";
    std::ostringstream gp;
    gp << "# Grain convergence against time (run: gnuplot grain_convergence.gp in this "
          "directory)\n"
       << "set terminal pngcairo size 900,650 noenhanced font 'Sans,12'\n"
       << "set output 'grain_convergence.png'\n"
       << "set datafile separator ','\nset datafile columnheaders\n"
       << "set logscale x\nset xlabel 'time since load application (days)'\n"
       << "set ylabel 'convergence (nm)'\nset key top left\nset grid\n"
       << "set title "
       << gpString((testLetter.empty() ? std::string("Grain") : "Test " + testLetter + ": grain") +
                   " convergence" +
                   (!measuredCsv.empty() && measured.empty() ? " (measurements withheld)" : ""))
       << "\n"
       << "plot 'convergence.csv' using " << t
       << ":(column('grain_nm')) with lines lw 2.5 lc rgb 'black' title 'model: grain'";
    if (model.column("halfgrain_nm") >= 0)
        gp << ", \\\n     '' using " << t
           << ":(column('halfgrain_nm')) with lines lw 1.5 dt 2 lc rgb '#1f77b4' "
              "title 'model: half grain'";
    if (model.column("contact_nm") >= 0)
        gp << ", \\\n     '' using " << t
           << ":(column('contact_nm')) with lines lw 1.5 dt 3 lc rgb '#2ca02c' "
              "title 'model: one contact'";
    if (!measured.empty())
        gp << ", \\\n     'grain_measured.csv' using 1:2 with points pt 7 ps 1.8 "
              "lc rgb '#d62728' title "
           << gpString("measured" + (testLetter.empty() ? "" : " (test " + testLetter + ")"));
    gp << "\n";
    scene::writeAtomically(dir / "grain_convergence.gp", gp.str());
    return runGnuplot(dir, "grain_convergence.gp");
}

bool plotContactPoints(const fs::path& dir) {
    struct Panel {
        const char* file;
        const char* label;
        const char* colour;
        bool present = false;
        std::size_t count = 0;
        double total = 0.0;
    };
    std::array<Panel, 2> panels = {{{"platen_contacts_start.csv", "start", "#d62728"},
                                    {"platen_contacts_end.csv", "end", "#1f77b4"}}};
    Extent extent;
    double fmax = 0.0;
    for (Panel& p : panels) {
        const fs::path path = dir / p.file;
        if (!fs::exists(path)) continue;
        const Csv csv = readCsv(path);
        const int cx = requireColumn(csv, "x_m", path), cy = requireColumn(csv, "y_m", path);
        const int cf = requireColumn(csv, "normal_force_N", path);
        p.present = true;
        for (const auto& row : csv.rows) {
            extent.add(kUm * cellNumber(row, cx, path), kUm * cellNumber(row, cy, path));
            const double f = cellNumber(row, cf, path);
            fmax = std::max(fmax, f);
            p.total += f;
            ++p.count;
        }
    }
    if (!panels[0].present && !panels[1].present)
        throw std::runtime_error((dir / "platen_contacts_start.csv").string() + " and " +
                                 (dir / "platen_contacts_end.csv").string() + ": both missing");
    // Disc area proportional to force: the largest force of both files gets a radius of 4 % of
    // the window, so the two panels share one scale.
    const double rmax = 0.04 * extent.span();
    std::ostringstream gp;
    gp << "# Contact points on the servo platen, sized by force (run: gnuplot contact_points.gp "
          "in this directory)\n"
       << "set terminal pngcairo size 1400,700 noenhanced font 'Sans,12'\n"
       << "set output 'contact_points.png'\n"
       << "set datafile separator ','\nset datafile columnheaders\n"
       << "set size ratio -1\nset xlabel 'x (um)'\nset ylabel 'y (um)'\n"
       << extent.ranges(0.08) << "set style fill transparent solid 0.55 border\nunset key\n"
       << "set multiplot layout 1,2 title "
       << gpString("Platen contacts, disc area ~ force (largest " + label(fmax) + " N)") << "\n";
    for (const Panel& p : panels) {
        gp << "set title "
           << gpString(std::string(p.label) + ": " +
                       (p.present ? std::to_string(p.count) + " contacts, total " +
                                        label(p.total, 4) + " N"
                                  : std::string("no ") + p.file))
           << "\n";
        if (p.present && p.count > 0) {
            gp << "plot '" << p.file << "' using (column('x_m')*" << kUm << "):(column('y_m')*"
               << kUm << "):(" << num(rmax) << "*sqrt(column('normal_force_N')/" << num(fmax)
               << ")) with circles lc rgb '" << p.colour << "'\n";
        } else {
            // An empty panel keeps the layout (and the scale) of the other one.
            gp << "plot 1/0 notitle\n";
        }
    }
    gp << "unset multiplot\n";
    scene::writeAtomically(dir / "contact_points.gp", gp.str());
    return runGnuplot(dir, "contact_points.gp");
}

bool plotForceChains(const fs::path& dir) {
    const std::array<std::pair<const char*, const char*>, 2> files = {
        {{"force_chains_start.csv", "start"}, {"force_chains_end.csv", "end"}}};
    std::array<std::size_t, 2> counts = {0, 0};
    std::array<bool, 2> present = {false, false};
    Extent extent;
    double fmax = 0.0;
    for (std::size_t k = 0; k < files.size(); ++k) {
        const fs::path path = dir / files[k].first;
        if (!fs::exists(path)) continue;
        present[k] = true;
        const Csv csv = readCsv(path);
        const std::array<int, 5> c = {
            requireColumn(csv, "x1_m", path), requireColumn(csv, "y1_m", path),
            requireColumn(csv, "x2_m", path), requireColumn(csv, "y2_m", path),
            requireColumn(csv, "force_N", path)};
        for (const auto& row : csv.rows) {
            extent.add(kUm * cellNumber(row, c[0], path), kUm * cellNumber(row, c[1], path));
            extent.add(kUm * cellNumber(row, c[2], path), kUm * cellNumber(row, c[3], path));
            fmax = std::max(fmax, cellNumber(row, c[4], path));
            ++counts[k];
        }
    }
    if (!present[0] && !present[1])
        throw std::runtime_error((dir / "force_chains_start.csv").string() + " and " +
                                 (dir / "force_chains_end.csv").string() + ": both missing");
    std::size_t broken = 0;
    const bool haveFailures = fs::exists(dir / "failures.csv");
    if (haveFailures) {
        const fs::path path = dir / "failures.csv";
        const Csv csv = readCsv(path);
        const int cx = requireColumn(csv, "x_m", path), cy = requireColumn(csv, "y_m", path);
        requireColumn(csv, "cause", path);
        for (const auto& row : csv.rows) {
            extent.add(kUm * cellNumber(row, cx, path), kUm * cellNumber(row, cy, path));
            ++broken;
        }
    }
    // Five force classes of the largest force of both files, each with its own line width: a
    // width per segment without gnuplot's (version-dependent) variable line widths.
    constexpr int kClasses = 5;
    const std::array<double, kClasses> widths = {0.4, 0.9, 1.6, 2.6, 4.0};
    std::ostringstream gp;
    gp << "# Force chains projected on x-y, width ~ force (run: gnuplot force_chains.gp in this "
          "directory)\n"
       << "set terminal pngcairo size 1400,800 noenhanced font 'Sans,12'\n"
       << "set output 'force_chains.png'\n"
       << "set datafile separator ','\nset datafile columnheaders\n"
       << "set size ratio -1\nset xlabel 'x (um)'\nset ylabel 'y (um)'\n"
       << extent.ranges(0.05)
       // The key sits below both panels at a fixed place, and the layout's margins are fixed,
       // so the two panels keep one size and one scale.
       << "set key at screen 0.5,0.02 center bottom horizontal maxrows 2 font ',10'\n"
       << "set multiplot layout 1,2 margins 0.06,0.98,0.2,0.9 spacing 0.08 title "
       << gpString("Force chains (bonds and contacts), largest force " + label(fmax) + " N")
       << "\n";
    const std::string x1 = "column('x1_m')*" + num(kUm), y1 = "column('y1_m')*" + num(kUm);
    const std::string dx = "(column('x2_m')-column('x1_m'))*" + num(kUm);
    const std::string dy = "(column('y2_m')-column('y1_m'))*" + num(kUm);
    for (std::size_t k = 0; k < files.size(); ++k) {
        const bool last = k + 1 == files.size();
        gp << "set title "
           << gpString(
                  std::string(files[k].second) + ": " +
                  (present[k] ? std::to_string(counts[k]) + " force-carrying links"
                              : std::string("no ") + files[k].first) +
                  (last && haveFailures ? ", " + std::to_string(broken) + " broken bonds" : ""))
           << "\n";
        std::vector<std::string> clauses;
        if (present[k] && counts[k] > 0) {
            for (int c = 0; c < kClasses; ++c) {
                const double lo = fmax * c / kClasses;
                // The top class is open-ended so that the largest force, as parsed back from the
                // script, cannot fall out of it.
                const std::string hi = c + 1 == kClasses ? "1e300" : num(fmax * (c + 1) / kClasses);
                clauses.push_back(
                    "'" + std::string(files[k].first) + "' using ((column('force_N') > " + num(lo) +
                    " && column('force_N') <= " + hi + ") ? " + x1 + " : 1/0):(" + y1 + "):(" + dx +
                    "):(" + dy + ") with vectors nohead lw " + num(widths[c]) +
                    " lc rgb '#303030'" +
                    (last ? " title " + gpString("F <= " + label(fmax * (c + 1) / kClasses) + " N")
                          : std::string(" notitle")));
            }
        }
        if (last && haveFailures && broken > 0) {
            const std::array<std::array<const char*, 3>, 3> kinds = {{
                {"strcol('cause') eq 'stress_corrosion'", "#d62728", "broken: stress corrosion"},
                {"strcol('cause') eq 'shear'", "#1f77b4", "broken: shear"},
                {"strcol('cause') ne 'stress_corrosion' && strcol('cause') ne 'shear'", "#8c8c8c",
                 "broken: other causes"},
            }};
            for (const auto& [test, colour, title] : kinds)
                clauses.push_back("'failures.csv' using ((" + std::string(test) +
                                  ") ? column('x_m')*" + num(kUm) + " : 1/0):(column('y_m')*" +
                                  num(kUm) + ") with points pt 7 ps 1.3 lc rgb '" + colour +
                                  "' title '" + title + "'");
        }
        if (clauses.empty()) clauses.emplace_back("1/0 notitle");
        gp << "plot ";
        for (std::size_t c = 0; c < clauses.size(); ++c)
            gp << (c == 0 ? "" : ", \\\n     ") << clauses[c];
        gp << "\n";
    }
    gp << "unset multiplot\n";
    scene::writeAtomically(dir / "force_chains.gp", gp.str());
    return runGnuplot(dir, "force_chains.gp");
}

bool plotCalibration(const fs::path& dir, const std::vector<std::uint64_t>& seeds,
                     const std::vector<std::string>& targets) {
    // fitted_curves.dat holds one block per seed and target (block seed x targets + target);
    // measured.csv names each point's target in its third column.
    const std::size_t n = std::max<std::size_t>(targets.size(), 1);
    std::ostringstream s;
    s << "# Fitted against measured convergence for `agedem calibrate` (gnuplot calibration.gp)\n"
      << "set terminal pngcairo size 900,650 font 'Sans,12'\n"
      << "set output 'calibration.png'\n"
      << "set datafile separator ','\n"
      << "set title 'Calibration: fitted (one line per seed" << (n > 1 ? " and test" : "")
      << ") against measured'\n"
      << "set logscale x\nset format x '10^{%L}'\n"
      << "set xlabel 'time (s)'\nset ylabel 'convergence (nm)'\nset key top left\n"
      << "plot ";
    for (std::size_t k = 0; k < seeds.size(); ++k)
        for (std::size_t t = 0; t < n; ++t) {
            std::string title = "seed " + std::to_string(seeds[k]);
            if (n > 1) title = targets[t] + ", " + title;
            s << "'fitted_curves.dat' index " << k * n + t
              << " using 1:($2*1e9) with lines lw 2 lc " << t + 1 << " dt " << k + 1 << " title "
              << gpString(title) << ", \\\n     ";
        }
    for (std::size_t t = 0; t < n; ++t) {
        s << "'measured.csv' skip 1 using 1:(";
        if (n > 1)
            s << "strcol(3) eq " << gpString(targets[t]) << " ? $2*1e9 : 1/0";
        else
            s << "$2*1e9";
        s << ") with points pt 7 ps 1.3 lc " << (n > 1 ? std::to_string(t + 1) : "rgb 'black'")
          << " title " << gpString(n > 1 ? "measured " + targets[t] : "measured")
          << (t + 1 < n ? ", \\\n     " : "\n");
    }
    scene::writeAtomically(dir / "calibration.gp", s.str());
    return runGnuplot(dir, "calibration.gp");
}

}  // namespace agedem::app
