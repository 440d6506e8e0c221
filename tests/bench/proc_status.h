#ifndef LOCUS_TESTS_BENCH_PROC_STATUS_H_
#define LOCUS_TESTS_BENCH_PROC_STATUS_H_

// Memory and CPU figures of a process for the benches that run a server
// child.

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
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

// CPU seconds (user + system) process `pid` has used, from /proc/PID/stat.
inline double ProcCpuSeconds(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Fields after the parenthesised command name; utime and stime are the
  // 12th and 13th of them.
  std::istringstream rest(stat.substr(stat.rfind(')') + 2));
  std::string field;
  double ticks = 0.0;
  for (int i = 1; i <= 13 && rest >> field; ++i) {
    if (i >= 12) ticks += std::strtod(field.c_str(), nullptr);
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

}  // namespace locus::bench

#endif  // LOCUS_TESTS_BENCH_PROC_STATUS_H_
