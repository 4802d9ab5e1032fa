// Internal header: a cached pair of FFTW plans for n x n real <-> half-complex transforms.
// FFTW types stay in surface/src (never in the public headers).
#pragma once

#include <complex>
#include <cstddef>

#include <fftw3.h>

namespace agedem::surface::detail {

/// Owns aligned buffers and one r2c + one c2r plan for an n x n grid (row-major, index
/// iy * n + ix; half spectrum index ky * (n / 2 + 1) + kx). Plans are made once per size and
/// thread (see forSize) with FFTW_ESTIMATE, which picks the same algorithm every run, so a
/// given input always produces bit-identical output (FFTW_MEASURE would not).
class FftwPlan2d {
  public:
    explicit FftwPlan2d(int n);
    ~FftwPlan2d();
    FftwPlan2d(const FftwPlan2d&) = delete;
    FftwPlan2d& operator=(const FftwPlan2d&) = delete;

    /// Plan for size n, created on first use and reused afterwards. The cache is thread-local
    /// so two threads never share buffers; plan creation itself is serialised by a mutex
    /// because the FFTW planner is not thread-safe.
    static FftwPlan2d& forSize(int n);

    [[nodiscard]] int n() const { return m_n; }
    [[nodiscard]] int halfColumns() const { return m_n / 2 + 1; }
    [[nodiscard]] std::size_t realSize() const { return m_realSize; }
    [[nodiscard]] std::size_t complexSize() const { return m_complexSize; }

    double* real() { return m_real; }
    std::complex<double>* spectrum() { return reinterpret_cast<std::complex<double>*>(m_spectrum); }

    /// real() -> spectrum(), unnormalised: X_k = sum_j h_j exp(-2 pi i k.j / n).
    void forward();
    /// spectrum() -> real(), unnormalised: h_j = sum_k X_k exp(+2 pi i k.j / n). Destroys the
    /// spectrum buffer (FFTW c2r overwrites its input); assumes Hermitian input.
    void backward();

  private:
    int m_n;
    std::size_t m_realSize;
    std::size_t m_complexSize;
    double* m_real = nullptr;
    fftw_complex* m_spectrum = nullptr;
    fftw_plan m_forward = nullptr;
    fftw_plan m_backward = nullptr;
};

}  // namespace agedem::surface::detail
