#include <agedem/corrosion/CvodeSession.hpp>

#include <cvode/cvode.h>
#include <cvode/cvode_diag.h>
#include <nvector/nvector_serial.h>
#include <spdlog/spdlog.h>
#include <sundials/sundials_config.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <sstream>
#include <utility>
#include <vector>

namespace agedem::corrosion {

namespace {

std::string flagMessage(const std::string& function, int flag) {
    std::ostringstream os;
    const char* name = CVodeGetReturnFlagName(flag);
    os << function << ": " << (name ? name : "unknown flag") << " (" << flag << ")";
    // CVodeGetReturnFlagName allocates its result with malloc (SUNDIALS 6.x and 7.x).
    std::free(const_cast<char*>(name));
    return os.str();
}

#if SUNDIALS_VERSION_MAJOR >= 7
void sundialsErrorHandler(int line, const char* func, const char* file, const char* msg,
                          SUNErrCode code, void* /*data*/, SUNContext /*ctx*/) {
    logger()->error("SUNDIALS {} ({}:{}): {} [code {}]", func ? func : "?", file ? file : "?", line,
                    msg ? msg : "", static_cast<int>(code));
}
#else
void cvodeErrorHandler(int code, const char* module, const char* function, char* msg,
                       void* /*data*/) {
    // CVODE warnings have positive codes (CV_WARNING), errors negative ones. Its warning is a
    // step below the round-off of t ("t + h = t"), which a limit within that round-off asks
    // for (a fast rate late in a run): the root search still finds the limit, and a step that
    // cannot go on is an error of its own, so the warning is for debugging, not for every run.
    if (code > 0) {
        logger()->debug("{} {}: {}", module ? module : "CVODE", function ? function : "?",
                        msg ? msg : "");
    } else {
        logger()->error("{} {}: {} [{}]", module ? module : "CVODE", function ? function : "?",
                        msg ? msg : "", code);
    }
}
#endif

}  // namespace

SolverError::SolverError(const std::string& function, int flag)
    : std::runtime_error(flagMessage(function, flag)), m_flag(flag) {}

void check(int flag, const char* function) {
    if (flag < 0) throw SolverError(function, flag);
}

std::shared_ptr<spdlog::logger> logger() {
    static std::mutex mutex;
    std::lock_guard<std::mutex> lock(mutex);
    if (auto existing = spdlog::get("corrosion")) return existing;
    auto created =
        std::make_shared<spdlog::logger>("corrosion", spdlog::default_logger()->sinks().begin(),
                                         spdlog::default_logger()->sinks().end());
    try {
        // initialize_logger (not register_logger) applies the global level, so that
        // `agedem --log debug` reaches this logger too.
        spdlog::initialize_logger(created);
    } catch (const spdlog::spdlog_ex&) {
        // Another module registered it between get() and here.
        if (auto existing = spdlog::get("corrosion")) return existing;
    }
    return created;
}

struct CvodeSession::Impl {
    CvodeProblem* problem = nullptr;
    std::size_t n = 0;
    std::size_t nRoots = 0;
    SUNContext ctx = nullptr;
    N_Vector y = nullptr;
    N_Vector absTol = nullptr;
    double relTol = 1e-6;
    SUNNonlinearSolver nls = nullptr;
    void* mem = nullptr;
    std::exception_ptr pending;

    ~Impl() {
        if (mem) CVodeFree(&mem);
        if (nls) SUNNonlinSolFree(nls);
        if (absTol) N_VDestroy(absTol);
        if (y) N_VDestroy(y);
        if (ctx) SUNContext_Free(&ctx);
    }

    void rethrowPending() {
        if (pending) {
            std::exception_ptr e = std::exchange(pending, nullptr);
            std::rethrow_exception(e);
        }
    }

    static int rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void* data) {
        auto* self = static_cast<Impl*>(data);
        try {
            std::span<const double> ys(N_VGetArrayPointer(yv), self->n);
            std::span<double> ds(N_VGetArrayPointer(ydot), self->n);
            self->problem->rhs(t, ys, ds);
            return 0;
        } catch (...) {
            self->pending = std::current_exception();
            return -1;  // unrecoverable: CVODE returns CV_RHSFUNC_FAIL
        }
    }

    /// Error weights 1 / (rtol |y_i| + atol_i), the same operations as CVODE's own vector
    /// tolerances, but read from this session's values at every call: CVODE's tolerance
    /// setters re-arm its weight function only at the next (re)initialisation, so changing a
    /// tolerance between steps needs the weights owned here.
    static int weights(N_Vector yv, N_Vector w, void* data) {
        auto* self = static_cast<Impl*>(data);
        const double* yp = N_VGetArrayPointer(yv);
        const double* atol = N_VGetArrayPointer(self->absTol);
        double* wp = N_VGetArrayPointer(w);
        for (std::size_t i = 0; i < self->n; ++i) {
            const double scale = self->relTol * std::abs(yp[i]) + atol[i];
            if (!(scale > 0.0)) return -1;
            wp[i] = 1.0 / scale;
        }
        return 0;
    }

    static int roots(sunrealtype t, N_Vector yv, sunrealtype* gout, void* data) {
        auto* self = static_cast<Impl*>(data);
        try {
            std::span<const double> ys(N_VGetArrayPointer(yv), self->n);
            self->problem->roots(t, ys, std::span<double>(gout, self->nRoots));
            return 0;
        } catch (...) {
            self->pending = std::current_exception();
            return -1;  // CV_RTFUNC_FAIL
        }
    }
};

CvodeSession::CvodeSession(std::size_t n, std::size_t nRoots, CvodeProblem& problem, double t0,
                           std::span<const double> y0, const CvodeOptions& options)
    : m_impl(std::make_unique<Impl>()) {
    if (n == 0) throw SolverError("CvodeSession: zero equations");
    if (y0.size() != n) throw SolverError("CvodeSession: y0 size does not match n");
    Impl& s = *m_impl;
    s.problem = &problem;
    s.n = n;
    s.nRoots = nRoots;
#if SUNDIALS_VERSION_MAJOR >= 7
    check(SUNContext_Create(SUN_COMM_NULL, &s.ctx), "SUNContext_Create");
    check(SUNContext_ClearErrHandlers(s.ctx), "SUNContext_ClearErrHandlers");
    check(SUNContext_PushErrHandler(s.ctx, sundialsErrorHandler, nullptr),
          "SUNContext_PushErrHandler");
#else
    check(SUNContext_Create(nullptr, &s.ctx), "SUNContext_Create");
#endif
    const auto len = static_cast<sunindextype>(n);
    s.y = N_VNew_Serial(len, s.ctx);
    s.absTol = N_VNew_Serial(len, s.ctx);
    if (!s.y || !s.absTol) throw SolverError("N_VNew_Serial returned NULL");
    std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(s.y));
    N_VConst(1e-12, s.absTol);

    const bool adams = options.method == CvodeMethod::AdamsFixedPoint;
    s.mem = CVodeCreate(adams ? CV_ADAMS : CV_BDF, s.ctx);
    if (!s.mem) throw SolverError("CVodeCreate returned NULL");
#if SUNDIALS_VERSION_MAJOR < 7
    check(CVodeSetErrHandlerFn(s.mem, cvodeErrorHandler, nullptr), "CVodeSetErrHandlerFn");
#endif
    check(CVodeInit(s.mem, &Impl::rhs, t0, s.y), "CVodeInit");
    check(CVodeSetUserData(s.mem, &s), "CVodeSetUserData");
    check(CVodeWFtolerances(s.mem, &Impl::weights), "CVodeWFtolerances");
    check(CVodeSetMaxNumSteps(s.mem, options.maxStepsPerCall), "CVodeSetMaxNumSteps");
    if (options.initialStep > 0.0)
        check(CVodeSetInitStep(s.mem, options.initialStep), "CVodeSetInitStep");
    if (adams) {
        s.nls = SUNNonlinSol_FixedPoint(s.y, 0, s.ctx);
        if (!s.nls) throw SolverError("SUNNonlinSol_FixedPoint returned NULL");
        check(CVodeSetNonlinearSolver(s.mem, s.nls), "CVodeSetNonlinearSolver");
    } else {
        check(CVDiag(s.mem), "CVDiag");
    }
    if (nRoots > 0) {
        check(CVodeRootInit(s.mem, static_cast<int>(nRoots), &Impl::roots), "CVodeRootInit");
        check(CVodeSetNoInactiveRootWarn(s.mem), "CVodeSetNoInactiveRootWarn");
    }
}

CvodeSession::~CvodeSession() = default;
CvodeSession::CvodeSession(CvodeSession&&) noexcept = default;
CvodeSession& CvodeSession::operator=(CvodeSession&&) noexcept = default;

std::size_t CvodeSession::size() const {
    return m_impl->n;
}
std::size_t CvodeSession::rootCount() const {
    return m_impl->nRoots;
}

void CvodeSession::setTolerances(double relTol, std::span<const double> absTol) {
    if (absTol.size() != m_impl->n) throw SolverError("CvodeSession: absTol size mismatch");
    std::copy(absTol.begin(), absTol.end(), N_VGetArrayPointer(m_impl->absTol));
    m_impl->relTol = relTol;  // Impl::weights reads both at the next step
}

void CvodeSession::setRootDirection(std::span<const int> direction) {
    if (direction.size() != m_impl->nRoots)
        throw SolverError("CvodeSession: root direction size mismatch");
    std::vector<int> dir(direction.begin(), direction.end());  // CVODE copies it
    check(CVodeSetRootDirection(m_impl->mem, dir.data()), "CVodeSetRootDirection");
}

void CvodeSession::setStopTime(double tStop) {
    check(CVodeSetStopTime(m_impl->mem, tStop), "CVodeSetStopTime");
}

void CvodeSession::reinit(double t0, std::span<const double> y0) {
    if (y0.size() != m_impl->n) throw SolverError("CvodeSession::reinit: size mismatch");
    std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(m_impl->y));
    check(CVodeReInit(m_impl->mem, t0, m_impl->y), "CVodeReInit");
}

CvodeSession::Status CvodeSession::step(double tout, double& t) {
    sunrealtype reached = 0.0;
    const int flag = CVode(m_impl->mem, tout, m_impl->y, &reached, CV_ONE_STEP);
    t = reached;
    m_impl->rethrowPending();
    check(flag, "CVode");
    if (flag == CV_ROOT_RETURN) return Status::Root;
    if (flag == CV_TSTOP_RETURN) return Status::StopTime;
    return Status::Step;
}

std::span<const double> CvodeSession::y() const {
    return {N_VGetArrayPointer(m_impl->y), m_impl->n};
}

void CvodeSession::rootInfo(std::span<int> rootsFound) const {
    if (rootsFound.size() != m_impl->nRoots)
        throw SolverError("CvodeSession::rootInfo: size mismatch");
    check(CVodeGetRootInfo(m_impl->mem, rootsFound.data()), "CVodeGetRootInfo");
}

double CvodeSession::currentTime() const {
    sunrealtype t = 0.0;
    check(CVodeGetCurrentTime(m_impl->mem, &t), "CVodeGetCurrentTime");
    return t;
}

CvodeStats CvodeSession::stats() const {
    CvodeStats s;
    check(CVodeGetNumSteps(m_impl->mem, &s.steps), "CVodeGetNumSteps");
    check(CVodeGetNumRhsEvals(m_impl->mem, &s.rhsEvals), "CVodeGetNumRhsEvals");
    check(CVodeGetNumGEvals(m_impl->mem, &s.rootEvals), "CVodeGetNumGEvals");
    check(CVodeGetNumErrTestFails(m_impl->mem, &s.errorTestFails), "CVodeGetNumErrTestFails");
    check(CVodeGetNumNonlinSolvConvFails(m_impl->mem, &s.nonlinearConvFails),
          "CVodeGetNumNonlinSolvConvFails");
    return s;
}

}  // namespace agedem::corrosion
