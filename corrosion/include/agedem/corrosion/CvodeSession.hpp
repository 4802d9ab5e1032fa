#pragma once
/// RAII wrapper of one SUNDIALS CVODE problem: SUNContext + serial N_Vectors + CVODE memory (+
/// the fixed-point nonlinear solver for Adams). Movable, not copyable (style-anchors 6, 9.4).
///
/// * Every SUNDIALS return code goes through check(flag, "CVodeXxx"), which throws SolverError
///   with the function name and CVodeGetReturnFlagName(flag).
/// * SUNDIALS error and warning messages go to the spdlog logger "corrosion"
///   (CVodeSetErrHandlerFn on 6.x, SUNContext_PushErrHandler on >= 7).
/// * The size is fixed for the life of a session: SUNDIALS 6.4 has no resize, so a change in the
///   number of equations (bond-store compaction) means constructing a new session.
/// * SUNDIALS types stay out of this header (pimpl): callers implement CvodeProblem with spans.
///   Exceptions thrown by the callbacks are caught at the C boundary, turned into an
///   unrecoverable CVODE return, and rethrown from the CvodeSession call that triggered them.

#include <cstddef>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>

namespace spdlog {
class logger;
}

namespace agedem::corrosion {

/// A SUNDIALS call failed. what() = "<function>: <CVODE flag name> (<flag>)".
class SolverError : public std::runtime_error {
  public:
    SolverError(const std::string& function, int flag);
    explicit SolverError(const std::string& message) : std::runtime_error(message), m_flag(0) {}
    int flag() const { return m_flag; }

  private:
    int m_flag;
};

/// Throws SolverError(function, flag) when flag < 0 (CVODE errors are negative).
void check(int flag, const char* function);

/// The module logger ("corrosion"), created on first use with the default logger's sinks.
std::shared_ptr<spdlog::logger> logger();

/// Right-hand side and root functions of an ODE system y' = f(t, y), g(t, y).
class CvodeProblem {
  public:
    virtual ~CvodeProblem() = default;
    virtual void rhs(double t, std::span<const double> y, std::span<double> ydot) = 0;
    virtual void roots(double t, std::span<const double> y, std::span<double> g) = 0;
};

enum class CvodeMethod {
    BdfDiagonal,      ///< BDF + Newton with the CVDiag diagonal Jacobian (exact for decoupled y_i)
    AdamsFixedPoint,  ///< Adams-Moulton + fixed-point iteration (no linear solver)
};

struct CvodeOptions {
    CvodeMethod method = CvodeMethod::BdfDiagonal;
    long maxStepsPerCall = 100000;  ///< CVodeSetMaxNumSteps (> 0)
    double initialStep = 0.0;       ///< s; 0 = CVODE's own estimate
};

/// Counters (CVodeGetNumSteps, ...).
struct CvodeStats {
    long steps = 0;
    long rhsEvals = 0;
    long rootEvals = 0;
    long errorTestFails = 0;
    long nonlinearConvFails = 0;
};

class CvodeSession {
  public:
    enum class Status { Step, Root, StopTime };

    /// Creates the context, vectors and CVODE memory for n equations and nRoots root functions,
    /// initialised at (t0, y0). The problem must outlive the session.
    CvodeSession(std::size_t n, std::size_t nRoots, CvodeProblem& problem, double t0,
                 std::span<const double> y0, const CvodeOptions& options = {});
    ~CvodeSession();
    CvodeSession(CvodeSession&&) noexcept;
    CvodeSession& operator=(CvodeSession&&) noexcept;
    CvodeSession(const CvodeSession&) = delete;
    CvodeSession& operator=(const CvodeSession&) = delete;

    std::size_t size() const;
    std::size_t rootCount() const;

    /// Relative tolerance and one absolute tolerance per equation (weights 1 / (rtol |y_i| +
    /// atol_i), as CVodeSVtolerances). Takes effect at the next step, also in the middle of an
    /// integration (the weights are computed by the session, not by CVODE's own setter).
    void setTolerances(double relTol, std::span<const double> absTol);
    /// CVodeSetRootDirection (-1 decreasing, +1 increasing, 0 both) per root function.
    void setRootDirection(std::span<const int> direction);
    /// CVodeSetStopTime.
    void setStopTime(double tStop);
    /// CVodeReInit at (t0, y0): drops the history after a jump of the right-hand side.
    void reinit(double t0, std::span<const double> y0);

    /// One internal step (CV_ONE_STEP) towards tout; t receives the time reached. Returns Root
    /// when a root function crossed zero (y is then at the root), StopTime at the stop time.
    Status step(double tout, double& t);
    /// Solution at the last returned time.
    std::span<const double> y() const;
    /// CVodeGetRootInfo: +1 / -1 / 0 per root function, after a Root return.
    void rootInfo(std::span<int> rootsFound) const;
    /// Current internal time of the integrator (CVodeGetCurrentTime).
    double currentTime() const;
    CvodeStats stats() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace agedem::corrosion
