// Internal helpers: wavevectors of an n x n periodic grid of side L.
#pragma once

#include <cmath>
#include <numbers>

namespace agedem::surface::detail {

/// Signed wave index of DFT bin k in [0, n): k for k <= n/2, k - n above (the even-n Nyquist
/// bin n/2 is kept positive; only |q| matters for an isotropic PSD).
inline int signedIndex(int k, int n) {
    return (2 * k <= n) ? k : k - n;
}

/// Wavevector step 2 pi / L, 1/m.
inline double waveStep(double size) {
    return 2.0 * std::numbers::pi / size;
}

/// True if the half-spectrum column kx is its own conjugate partner column (kx = 0 and, for
/// even n, the Nyquist column n/2). In such columns entry ky pairs with (n - ky) mod n.
inline bool selfConjugateColumn(int kx, int n) {
    return kx == 0 || (n % 2 == 0 && 2 * kx == n);
}

/// Number of full-spectrum modes one half-spectrum entry stands for (1 or 2).
inline double modeWeight(int kx, int n) {
    return selfConjugateColumn(kx, n) ? 1.0 : 2.0;
}

}  // namespace agedem::surface::detail
