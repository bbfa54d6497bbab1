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

// The estimated distance of a converging history from its limit, from the
// changes over a window, e(k) = v(k) - v(k - window), over a span of the
// later half of the history (at least kSettlingMinWindows, at most
// kSettlingMaxWindows windows): the least-squares fit of the two-term
// recurrence e(k) = a1 e(k - window) + a2 e(k - 2 window), which a sum of two
// geometric modes obeys exactly (two rates, or a damped oscillation), gives
// the sum of the changes still to come from the last value; to it is added
// the fit's largest misfit over the span divided by (1 - rho), rho the
// recurrence's spectral radius per window (what the recurrence does not
// explain, accumulated over its tail). The result is the larger of that and
// the spread |values[i] - values.back()| over the last window (an
// oscillation within it). Infinite when the recurrence does not contract
// (rho >= 1), with fewer than kSettlingMinWindows windows + 1 entries, or
// with a value that is not finite. When every change over the span is at or
// below `floor` the largest of them is taken as it is (noise about a
// converged value).
inline constexpr long kSettlingMinWindows = 10;
inline constexpr long kSettlingMaxWindows = 50;
double SettlingDistance(const std::vector<double>& values, int window, double floor);

// The last `lines` lines of `text`.
std::string Tail(const std::string& text, int lines);

}  // namespace rotortrim::openfoam
