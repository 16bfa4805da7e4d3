#include "bench/ocr_service_process.h"

#include <dirent.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace signmap::bench {

void PinTo(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c = 0; c < 64; ++c) {
    if (cpu < 0 || c == cpu) CPU_SET(c, &set);
  }
  if (sched_setaffinity(0, sizeof(set), &set) != 0) std::perror("sched_setaffinity");
}

ServiceProcess::ServiceProcess(const std::string& binary, const std::vector<std::string>& args,
                               int cpu, const std::string& dir) {
  const std::string port_file = dir + "/port";
  log_file_ = dir + "/service.log";
  std::remove(port_file.c_str());
  std::vector<std::string> argv_s = {binary, "--listen_address=127.0.0.1:0",
                                     "--port_file=" + port_file};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  pid_ = fork();
  if (pid_ == 0) {
    PinTo(cpu);  // inherited by every thread and by the service's OMP re-exec
    setenv("OMP_THREAD_LIMIT", "1", 1);
    if (std::freopen(log_file_.c_str(), "w", stdout) != nullptr) dup2(fileno(stdout), 2);
    std::vector<char*> argv;
    for (std::string& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  // Loading the engines takes ~1 s idle; allow 120 s on a busy machine.
  for (int i = 0; i < 1200 && pid_ > 0; ++i) {
    std::ifstream in(port_file);
    if (in >> port_ && port_ > 0) return;
    port_ = 0;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) pid_ = -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

ServiceProcess::~ServiceProcess() { Stop(); }

void ServiceProcess::Stop() {
  int status = 0;
  if (pid_ > 0 && kill(pid_, SIGTERM) == 0) waitpid(pid_, &status, 0);
  pid_ = -1;
}

std::string ServiceProcess::target() const { return absl::StrCat("127.0.0.1:", port_); }

std::string ServiceProcess::log() const {
  std::ifstream in(log_file_);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

int64_t ServiceProcess::ThreadsCpuNs() const {
  const std::string dir = absl::StrCat("/proc/", pid_, "/task");
  int64_t sum = 0;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      if (e->d_name[0] == '.') continue;
      int64_t ns = 0;  // first field: time on the CPU [ns]
      std::ifstream(dir + "/" + e->d_name + "/schedstat") >> ns;
      sum += ns;
    }
    closedir(d);
  }
  return sum;
}

int64_t ServiceProcess::TotalCpuNs() const {
  std::ifstream in(absl::StrCat("/proc/", pid_, "/stat"));
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t close = s.rfind(')');  // the command name may contain spaces
  if (close == std::string::npos || close + 2 > s.size()) return 0;
  const std::vector<std::string> fields = absl::StrSplit(s.substr(close + 2), ' ');
  if (fields.size() < 13) return 0;  // [11] utime, [12] stime: fields 14, 15 of proc(5)
  const int64_t ticks = std::stoll(fields[11]) + std::stoll(fields[12]);
  return ticks * (1'000'000'000LL / sysconf(_SC_CLK_TCK));
}

ServiceProcess::Memory ServiceProcess::ResidentMemory() const {
  Memory m;
  std::ifstream in(absl::StrCat("/proc/", pid_, "/status"));
  for (std::string line; std::getline(in, line);) {
    // "VmRSS:\t  123456 kB"
    int64_t* field = line.rfind("VmRSS:", 0) == 0   ? &m.rss_kib
                     : line.rfind("VmHWM:", 0) == 0 ? &m.hwm_kib
                                                    : nullptr;
    if (field != nullptr) *field = std::strtoll(line.c_str() + 6, nullptr, 10);
  }
  return m;
}

}  // namespace signmap::bench
