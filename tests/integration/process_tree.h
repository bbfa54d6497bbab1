// Signalling a process tree (an mpirun job and its ranks, which may sit in
// process groups of their own), for the fault tests and load_bench.
#pragma once

#include <signal.h>
#include <sys/types.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace rotortrim::testing {

// Sends `sig` to `pid` and all its descendants (mpirun's ranks may be in
// process groups of their own); with `descendants_only`, not to `pid` itself
// (the ranks of an mpirun job, as srun and scancel deliver a signal). A
// `depth` >= 0 stops that many generations below `pid` (1: its children).
inline void SignalTree(pid_t pid, int sig, bool descendants_only = false, int depth = -1) {
  std::map<pid_t, std::vector<pid_t>> children;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const size_t close = line.rfind(')');  // the command may hold spaces
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state;
    pid_t ppid;
    if (rest >> state >> ppid) children[ppid].push_back(std::stoi(name));
  }
  std::vector<std::pair<pid_t, int>> todo{{pid, 0}};  // pid, generation below `pid`
  while (!todo.empty()) {
    const auto [p, generation] = todo.back();
    todo.pop_back();
    if (!descendants_only || p != pid) kill(p, sig);
    if (depth >= 0 && generation >= depth) continue;
    for (pid_t c : children[p]) todo.push_back({c, generation + 1});
  }
}

}  // namespace rotortrim::testing
