#include "FftwPlan2d.hpp"

#include <map>
#include <memory>
#include <mutex>
#include <new>

namespace agedem::surface::detail {

namespace {
std::mutex& plannerMutex() {
    static std::mutex mutex;
    return mutex;
}
}  // namespace

FftwPlan2d::FftwPlan2d(int n)
    : m_n(n),
      m_realSize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n)),
      m_complexSize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n / 2 + 1)) {
    std::lock_guard<std::mutex> lock(plannerMutex());
    m_real = static_cast<double*>(fftw_malloc(sizeof(double) * m_realSize));
    m_spectrum = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * m_complexSize));
    if (m_real == nullptr || m_spectrum == nullptr) {
        fftw_free(m_real);
        fftw_free(m_spectrum);
        throw std::bad_alloc();
    }
    m_forward = fftw_plan_dft_r2c_2d(n, n, m_real, m_spectrum, FFTW_ESTIMATE);
    m_backward = fftw_plan_dft_c2r_2d(n, n, m_spectrum, m_real, FFTW_ESTIMATE);
}

FftwPlan2d::~FftwPlan2d() {
    std::lock_guard<std::mutex> lock(plannerMutex());
    fftw_destroy_plan(m_forward);
    fftw_destroy_plan(m_backward);
    fftw_free(m_real);
    fftw_free(m_spectrum);
}

FftwPlan2d& FftwPlan2d::forSize(int n) {
    thread_local std::map<int, std::unique_ptr<FftwPlan2d>> cache;
    auto it = cache.find(n);
    if (it == cache.end()) {
        it = cache.emplace(n, std::make_unique<FftwPlan2d>(n)).first;
    }
    return *it->second;
}

void FftwPlan2d::forward() {
    fftw_execute(m_forward);
}

void FftwPlan2d::backward() {
    fftw_execute(m_backward);
}

}  // namespace agedem::surface::detail
