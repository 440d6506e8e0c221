#ifndef LOCUS_TESTS_BENCH_PROC_STATUS_H_
#define LOCUS_TESTS_BENCH_PROC_STATUS_H_

// Memory figures of a process for the benches that run a server child.

#include <cstdlib>
#include <fstream>
#include <string>

namespace locus::bench {

// A "Name:   N kB" field of /proc/PID/status (kB), -1 when absent.
inline long ProcStatusKb(int pid, const std::string& name) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(name + ":", 0) == 0) {
      return std::strtol(line.c_str() + name.size() + 1, nullptr, 10);
    }
  }
  return -1;
}

}  // namespace locus::bench

#endif  // LOCUS_TESTS_BENCH_PROC_STATUS_H_
