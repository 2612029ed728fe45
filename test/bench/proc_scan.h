#pragma once
// What the soak benchmarks read from /proc: a process's memory, its open file descriptors and
// the live processes of a name with their parents (to count torcs-bin children).
#include <dirent.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

// The text of a /proc file, "" when the process is gone (libstdc++ throws from a read that
// fails with ESRCH when it exits between opendir and read).
inline std::string readProcFile(const std::string& path) {
  try {
    std::ifstream in(path);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  } catch (const std::exception&) {
    return "";
  }
}

// A field of /proc/<pid>/status in kB (VmRSS, VmHWM); pid is a number or "self". -1 if absent.
inline long statusKb(const std::string& pid, const std::string& field) {
  std::istringstream in(readProcFile("/proc/" + pid + "/status"));
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(field + ":", 0) == 0) return std::atol(line.c_str() + field.size() + 1);
  return -1;
}

// Open file descriptors of process `pid` (a number or "self"); for "self" without the one
// this count opens to read the directory.
inline int countFds(const std::string& pid) {
  int n = 0;
  if (DIR* d = ::opendir(("/proc/" + pid + "/fd").c_str())) {
    while (const dirent* e = ::readdir(d))
      if (e->d_name[0] != '.') ++n;
    ::closedir(d);
  }
  return pid == "self" ? n - 1 : n;
}

// (pid, parent pid) of every live (not zombie) process named `comm`.
inline std::vector<std::pair<int, int>> processes(const std::string& comm) {
  std::vector<std::pair<int, int>> out;
  DIR* d = ::opendir("/proc");
  if (!d) return out;
  while (const dirent* e = ::readdir(d)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    const std::string text = readProcFile(std::string("/proc/") + e->d_name + "/stat");
    const auto open = text.find('('), close = text.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    std::istringstream rest(text.substr(close + 2));
    std::string state;
    int ppid = 0;
    rest >> state >> ppid;
    if (text.substr(open + 1, close - open - 1) == comm && state != "Z")
      out.emplace_back(std::atoi(e->d_name), ppid);
  }
  ::closedir(d);
  return out;
}

// pids of the live processes named `comm` whose parent is `parent`.
inline std::vector<int> childrenNamed(const std::string& comm, int parent) {
  std::vector<int> out;
  for (const auto& [pid, ppid] : processes(comm))
    if (ppid == parent) out.push_back(pid);
  return out;
}
