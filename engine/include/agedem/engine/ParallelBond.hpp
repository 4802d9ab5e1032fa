#pragma once
/// Closed-form parallel-bond relations (Potyondy & Cundall 2004; PFC5 linearpbond).
/// Header-only: used by the bond force loop, the corrosion clocks and the tests.

#include <agedem/engine/Types.hpp>

#include <cmath>
#include <numbers>

namespace agedem::engine::pbond {

/// Cross-section of a bond of radius rb (m): A = pi rb^2, I = pi rb^4 / 4, J = 2 I.
struct Section {
    double area;     ///< m^2
    double inertia;  ///< m^4 (bending)
    double polar;    ///< m^4 (twist)
};
inline Section section(double rb) {
    const double a = std::numbers::pi * rb * rb;
    const double i = 0.25 * std::numbers::pi * rb * rb * rb * rb;
    return {a, i, 2.0 * i};
}

/// Deformation state of a bond (what the total formulation stores).
struct Deformation {
    double un;     ///< normal opening, m (> 0 tension)
    double us;     ///< |shear displacement|, m
    double twist;  ///< |twist rotation|, rad
    double bend;   ///< |bending rotation|, rad
};

/// Peak rim stresses, moment-contribution factor 1 (P&C 2004 eq. 11-12):
/// sigma = Fn/A + |Mb| Rb / I (tension-positive), tau = |Fs|/A + |Mt| Rb / J.
struct Stress {
    double sigma;  ///< Pa
    double tau;    ///< Pa
};

/// Stresses of a bond of radius rb with stiffnesses knBar, ksBar (Pa/m) under a given
/// deformation. With Fn = kn A un, Mb = kn I theta_b: sigma = kn (un + theta_b rb); likewise
/// tau = ks (us + theta_t rb). The axial part is independent of rb, the bending part linear in it.
inline Stress stressFromDeformation(const Deformation& d, double rb, double knBar, double ksBar) {
    return {knBar * (d.un + d.bend * rb), ksBar * (d.us + d.twist * rb)};
}

/// Loads a bond carries (P&C 2004 parallel-bond law in total form, moment-contribution 1).
struct Loads {
    double fn;  ///< normal force kn A un, N (tension-positive)
    double fs;  ///< |shear force| ks A |us|, N
    double mt;  ///< |twisting moment| ks J |theta_t|, N m
    double mb;  ///< |bending moment| kn I |theta_b|, N m
};

/// Loads of a bond of radius rb (m) with stiffnesses knBar, ksBar (Pa/m) under a deformation:
/// the same magnitudes the bond force loop applies to its two particles.
inline Loads loadsFromDeformation(const Deformation& d, double rb, double knBar, double ksBar) {
    const Section s = section(rb);
    return {knBar * s.area * d.un, ksBar * s.area * d.us, ksBar * s.polar * d.twist,
            knBar * s.inertia * d.bend};
}

/// Stresses of a bond of radius rb carrying fixed loads (tension-positive Fn, |Mb|, |Fs|, |Mt|).
inline Stress stressFromLoads(double fn, double fs, double mt, double mb, double rb) {
    const Section s = section(rb);
    return {fn / s.area + mb * rb / s.inertia, fs / s.area + mt * rb / s.polar};
}

/// Strain energy stored in a bond (J):
/// Fn^2/(2 kn A) + Fs^2/(2 ks A) + Mt^2/(2 ks J) + Mb^2/(2 kn I).
inline double strainEnergy(const Deformation& d, double rb, double knBar, double ksBar) {
    const Section s = section(rb);
    return 0.5 * knBar * s.area * d.un * d.un + 0.5 * ksBar * s.area * d.us * d.us +
           0.5 * ksBar * s.polar * d.twist * d.twist + 0.5 * knBar * s.inertia * d.bend * d.bend;
}

}  // namespace agedem::engine::pbond
