// What trim-openfoam reads from simpleFoam's log: the iteration count, the
// initial residuals of the last iteration and rotorDisk's thrust ("Effective
// lift", printed every iteration).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace rotortrim::openfoam {

struct SolverLog {
  int iterations = 0;                           // "Time = N" lines
  int completed = 0;                            // "ExecutionTime = " lines (iteration ends)
  std::string time;                             // N of the last "Time = N"
  std::string completed_time;                   // N of the last iteration that ended
  bool fatal = false;                           // "FOAM FATAL"
  std::map<std::string, double> last_residual;  // U (max of Ux, Uy, Uz), p, k, omega
  std::vector<double> lift;                     // rotorDisk "Effective lift", N, per iteration
};

// Reads a log as it grows: Feed() takes any chunk (lines may be split
// between chunks; a partial last line waits for its end).
class SolverLogParser {
 public:
  void Feed(const std::string& chunk);
  const SolverLog& log() const { return log_; }

 private:
  void Line(const std::string& line);
  SolverLog log_;
  std::string partial_;
};

SolverLog ParseSolverLog(const std::string& text);

// The largest last initial residual of U, p, k and omega (those present);
// infinity if there is none.
double LargestResidual(const SolverLog& log);

// The estimated distance of a converging history from its limit: the
// larger of (a) the largest |values[i] - values.back()| over the last
// `window` entries (an oscillation or a drift within the window) and (b)
// what a geometric convergence at the observed rate still has to go: with
// the changes over the last two windows d1 = |v(n) - v(n-w)|, d2 = |v(n-w) -
// v(n-2w)| and r = d1 / d2, d1 r / (1 - r) (infinite when r >= 1). A d1 at
// or below `floor` is taken as the distance itself (noise about a converged
// value, not extrapolated). Infinity with fewer than 2 window + 1 entries or
// a value that is not finite. A drift of 1e-4 per window that slows by only
// 10 % per window is 9e-4 from its end, which (a) alone would pass.
double SettlingDistance(const std::vector<double>& values, int window, double floor);

// The last `lines` lines of `text`.
std::string Tail(const std::string& text, int lines);

}  // namespace rotortrim::openfoam
