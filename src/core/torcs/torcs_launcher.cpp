#include "rcbc/torcs/torcs_launcher.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace rcbc::torcs {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxCars = 10;
constexpr const char* kModule = "rcbc_scr";

std::string envOr(const char* name, const std::string& fallback = "") {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

std::vector<std::string> splitPath(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ':'))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw TorcsLaunchError("TorcsLauncher: cannot read " + p.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeFile(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw TorcsLaunchError("TorcsLauncher: cannot write " + p.string());
}

void replaceAll(std::string& s, const std::string& key, const std::string& value) {
  for (std::size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size()))
    s.replace(at, key.size(), value);
}

std::string formatNumber(double v) {
  std::ostringstream ss;
  ss.precision(9);
  ss << v;
  return ss.str();
}

// Only names TORCS can take as a file or section name, without XML metacharacters.
bool plainName(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) return false;
  return s != "." && s != "..";
}

// Symlinks every entry of `from` into `to`, except `skip` (made a real dir instead).
void linkEntries(const fs::path& from, const fs::path& to, const std::string& skip) {
  fs::create_directories(to);
  for (const auto& e : fs::directory_iterator(from)) {
    const fs::path name = e.path().filename();
    const fs::path link = to / name;
    if (name == skip) continue;
    std::error_code ec;
    fs::remove(link, ec);
    fs::create_symlink(e.path(), link);
  }
}

}  // namespace

void pinCallingThreadToCpu(int cpu) {
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  if (cpu < 0 || cpu >= CPU_SETSIZE)
    throw TorcsLaunchError("pinCallingThreadToCpu: no CPU " + std::to_string(cpu));
  CPU_SET(cpu, &cpus);
  if (sched_setaffinity(0, sizeof cpus, &cpus) != 0)  // 0: the calling thread
    throw TorcsLaunchError("pinCallingThreadToCpu: cannot run on CPU " + std::to_string(cpu) + ": " +
                           std::strerror(errno));
}

std::string toString(const TorcsExit& e) {
  if (e.signaled) {
    const char* name = ::sigabbrev_np(e.signal);
    return "was killed by signal " + std::to_string(e.signal) +
           (name ? std::string(" (SIG") + name + ")" : "");
  }
  if (e.exited) return "exited with status " + std::to_string(e.code);
  return "ended";
}

void TorcsLaunchOptions::validate() const {
  auto fail = [](const std::string& what) { throw TorcsLaunchError("TorcsLaunchOptions: " + what); };
  if (!plainName(track_name)) fail("track_name '" + track_name + "' is not a plain directory name");
  if (!plainName(track_category))
    fail("track_category '" + track_category + "' is not a plain directory name");
  if (!plainName(car_model)) fail("car_model '" + car_model + "' is not a plain directory name");
  if (laps < 1 || laps > 100000) fail("laps must be in 1..100000, got " + std::to_string(laps));
  if (cars < 1 || cars > kMaxCars) fail("cars must be in 1..10, got " + std::to_string(cars));
  if (base_port < 1024 || base_port + cars - 1 > 65535)
    fail("base_port must be in 1024..65535 with room for the cars, got " + std::to_string(base_port));
  if (!(client_timeout_s > 0) || !std::isfinite(client_timeout_s))
    fail("client_timeout_s must be a positive number of seconds, got " + formatNumber(client_timeout_s));
  if (!(client_gone_s >= 0) || !std::isfinite(client_gone_s))
    fail("client_gone_s must be >= 0 seconds (0: never), got " + formatNumber(client_gone_s));
  in_addr addr{};
  if (inet_pton(AF_INET, bind_address.c_str(), &addr) != 1)
    fail("bind_address '" + bind_address + "' is not an IPv4 address");
  for (const auto& [module, idx] : opponents) {
    if (!plainName(module) || module == kModule)
      fail("opponent module '" + module + "' is not a stock robot name");
    if (idx < 0 || idx > 99) fail("opponent idx " + std::to_string(idx) + " out of 0..99");
  }
  if (cars + static_cast<int>(opponents.size()) > 40) fail("at most 40 cars in a race");
  const long cpus = ::sysconf(_SC_NPROCESSORS_ONLN);
  if (cpu < -1 || (cpus > 0 && cpu >= cpus))
    fail("cpu " + std::to_string(cpu) + " is not one of this machine's CPUs 0.." + std::to_string(cpus - 1) +
         " (-1: any)");
}

TorcsLauncher::TorcsLauncher(TorcsLaunchOptions options) : options_(std::move(options)) {
  options_.validate();
}

TorcsLauncher::~TorcsLauncher() {
  stop(1.0);
  if (own_run_dir_ && !options_.keep_run_dir && !run_dir_.empty()) {
    std::error_code ec;
    fs::remove_all(run_dir_, ec);  // symlinks are removed, never followed
  }
}

std::string TorcsLauncher::findModuleDir(const std::string& preferred) {
  std::vector<std::string> dirs;
  // An explicit choice is the only candidate: falling back elsewhere would hide a typo.
  if (!preferred.empty()) {
    dirs.push_back(preferred);
  } else {
    if (auto e = envOr("RCBC_TORCS_MODULE_DIR"); !e.empty()) dirs.push_back(e);
#ifdef RCBC_TORCS_MODULE_BUILD_DIR
    dirs.push_back(RCBC_TORCS_MODULE_BUILD_DIR);
#endif
#ifdef RCBC_TORCS_MODULE_INSTALL_DIR
    dirs.push_back(RCBC_TORCS_MODULE_INSTALL_DIR);
#endif
    for (const auto& p : splitPath(envOr("CMAKE_PREFIX_PATH"))) dirs.push_back(p + "/lib/rcbc/torcs");
  }
  std::string searched;
  for (const auto& d : dirs) {
    if (fs::exists(fs::path(d) / "drivers" / kModule / (std::string(kModule) + ".so")))
      return fs::absolute(d).string();
    searched += "\n  " + d;
  }
  throw TorcsLaunchError(
      "TorcsLauncher: the TORCS robot module drivers/rcbc_scr/rcbc_scr.so was not found in:" +
      (searched.empty() ? std::string("\n  (no candidate directories)") : searched) +
      "\nBuild it: run scripts/fetch_torcs_headers and configure with "
      "-DRCBC_TORCS_HEADERS=~/.cache/rcbc/torcs-src "
      "(scripts/setup does both), or set RCBC_TORCS_MODULE_DIR.");
}

std::string TorcsLauncher::findTemplateDir(const std::string& preferred) {
  std::vector<std::string> dirs;
  if (!preferred.empty()) {
    dirs.push_back(preferred);
  } else {
    if (auto e = envOr("RCBC_TORCS_CONFIG_DIR"); !e.empty()) dirs.push_back(e);
#ifdef RCBC_TORCS_CONFIG_SOURCE_DIR
    dirs.push_back(RCBC_TORCS_CONFIG_SOURCE_DIR);
#endif
#ifdef RCBC_TORCS_CONFIG_INSTALL_DIR
    dirs.push_back(RCBC_TORCS_CONFIG_INSTALL_DIR);
#endif
    for (const auto& p : splitPath(envOr("CMAKE_PREFIX_PATH")))
      dirs.push_back(p + "/share/rcbc/config/torcs");
  }
  std::string searched;
  for (const auto& d : dirs) {
    if (fs::exists(fs::path(d) / "race.xml.in") && fs::exists(fs::path(d) / "rcbc_scr.xml.in"))
      return fs::absolute(d).string();
    searched += "\n  " + d;
  }
  throw TorcsLaunchError(
      "TorcsLauncher: race.xml.in and rcbc_scr.xml.in (rcbc's config/torcs) not found in:" +
      (searched.empty() ? std::string("\n  (no candidate directories)") : searched) +
      "\nSet TorcsLaunchOptions::template_dir or RCBC_TORCS_CONFIG_DIR.");
}

void TorcsLauncher::prepareRunDir() {
  const fs::path lib(options_.torcs_lib_dir), data(options_.torcs_data_dir);
  const fs::path bin = lib / "torcs-bin";
  if (access(bin.c_str(), X_OK) != 0)
    throw TorcsLaunchError("TorcsLauncher: " + bin.string() +
                           " not found or not executable; install the Debian packages torcs and torcs-data "
                           "(scripts/setup) or set torcs_lib_dir");
  if (!fs::is_directory(lib / "lib") || !fs::is_directory(lib / "drivers"))
    throw TorcsLaunchError("TorcsLauncher: " + lib.string() +
                           " lacks lib/ or drivers/; is it TORCS's lib dir?");
  if (!fs::is_directory(data / "tracks") || !fs::exists(data / "config" / "raceengine.xml"))
    throw TorcsLaunchError(
        "TorcsLauncher: " + data.string() +
        " lacks tracks/ or config/raceengine.xml; install torcs-data or set torcs_data_dir");
  const fs::path track = data / "tracks" / options_.track_category / options_.track_name;
  if (!fs::exists(track / (options_.track_name + ".xml"))) {
    std::string known;
    std::error_code ec;
    if (fs::is_directory(data / "tracks" / options_.track_category, ec))
      for (const auto& e : fs::directory_iterator(data / "tracks" / options_.track_category))
        known += " " + e.path().filename().string();
    throw TorcsLaunchError("TorcsLauncher: track '" + options_.track_category + "/" + options_.track_name +
                           "' not found under " + (data / "tracks").string() +
                           (known.empty() ? std::string(" (no such category; try road, oval, dirt)")
                                          : "; tracks in this category:" + known));
  }
  if (!fs::exists(data / "cars" / options_.car_model / (options_.car_model + ".xml")))
    throw TorcsLaunchError("TorcsLauncher: car '" + options_.car_model + "' not found under " +
                           (data / "cars").string());
  for (const auto& [module, idx] : options_.opponents)
    if (!fs::exists(lib / "drivers" / module / (module + ".so")))
      throw TorcsLaunchError("TorcsLauncher: opponent robot module '" + module + "' not found under " +
                             (lib / "drivers").string());
  module_dir_ = findModuleDir(options_.module_dir);
  template_dir_ = findTemplateDir(options_.template_dir);

  if (run_dir_.empty()) {
    if (!options_.run_dir.empty()) {
      run_dir_ = fs::absolute(options_.run_dir).string();
      fs::create_directories(run_dir_);
    } else {
      std::string pattern = (fs::path(envOr("TMPDIR", "/tmp")) / "rcbc-torcs-XXXXXX").string();
      if (!mkdtemp(pattern.data()))
        throw TorcsLaunchError("TorcsLauncher: cannot create a run dir " + pattern + ": " +
                               std::strerror(errno));
      run_dir_ = pattern;
      own_run_dir_ = true;
    }
  }
  const fs::path run(run_dir_);
  // lib/: the system's entries, drivers/ rebuilt with our module added.
  linkEntries(lib, run / "lib", "drivers");
  linkEntries(lib / "drivers", run / "lib" / "drivers", kModule);
  {
    std::error_code ec;
    fs::remove(run / "lib" / "drivers" / kModule, ec);
    fs::create_directory_symlink(fs::path(module_dir_) / "drivers" / kModule,
                                 run / "lib" / "drivers" / kModule);
  }
  // data/: the system's entries, drivers/ with our module's own robotdef.
  linkEntries(data, run / "data", "drivers");
  linkEntries(data / "drivers", run / "data" / "drivers", kModule);
  fs::create_directories(run / "data" / "drivers" / kModule);
  // local/: what setup_linux.sh gives a user's ~/.torcs.
  const fs::path local = run / "local";
  for (const char* d : {"config/raceman", "drivers/human", "results/quickrace"})
    fs::create_directories(local / d);
  for (const char* f : {"config/raceengine.xml", "config/style.xsl", "config/screen.xml", "config/graph.xml",
                        "config/sound.xml", "drivers/human/car.xml", "drivers/human/human.xml",
                        "drivers/human/preferences.xml"}) {
    if (fs::exists(data / f)) fs::copy_file(data / f, local / f, fs::copy_options::overwrite_existing);
  }
  for (const auto& e : fs::directory_iterator(data / "config" / "raceman"))
    fs::copy_file(e.path(), local / "config" / "raceman" / e.path().filename(),
                  fs::copy_options::overwrite_existing);
  // A stale robotdef in local/ would shadow ours (TORCS reads local/ first).
  std::error_code ec;
  fs::remove_all(local / "drivers" / kModule, ec);
}

void TorcsLauncher::writeRaceFiles() {
  const fs::path run(run_dir_);
  std::string drivers;
  int n = 0;
  for (int i = 0; i < options_.cars; ++i)
    drivers += "    <section name=\"" + std::to_string(++n) + "\">\n      <attnum name=\"idx\" val=\"" +
               std::to_string(i) + "\"/>\n      <attstr name=\"module\" val=\"" + kModule +
               "\"/>\n    </section>\n";
  for (const auto& [module, idx] : options_.opponents)
    drivers += "    <section name=\"" + std::to_string(++n) + "\">\n      <attnum name=\"idx\" val=\"" +
               std::to_string(idx) + "\"/>\n      <attstr name=\"module\" val=\"" + module +
               "\"/>\n    </section>\n";
  std::string race = readFile(fs::path(template_dir_) / "race.xml.in");
  replaceAll(race, "@TRACK_NAME@", options_.track_name);
  replaceAll(race, "@TRACK_CATEGORY@", options_.track_category);
  replaceAll(race, "@LAPS@", std::to_string(options_.laps));
  replaceAll(race, "@DRIVERS@", drivers);
  writeFile(run / "race.xml", race);
  // Graphics mode starts from the menu: make our race the local Quick Race.
  writeFile(run / "local" / "config" / "raceman" / "quickrace.xml", race);

  std::string robots;
  for (int i = 0; i < kMaxCars; ++i)
    robots += "      <section name=\"" + std::to_string(i) +
              "\">\n        <attstr name=\"name\" val=\"rcbc_scr " + std::to_string(i + 1) +
              "\"/>\n        <attstr name=\"team\" val=\"rcbc\"/>\n" +
              "        <attstr name=\"author\" val=\"rcbc\"/>\n        <attstr name=\"car name\" val=\"" +
              options_.car_model + "\"/>\n        <attnum name=\"race number\" val=\"" +
              std::to_string(i + 1) + "\"/>\n      </section>\n";
  std::string robotdef = readFile(fs::path(template_dir_) / "rcbc_scr.xml.in");
  replaceAll(robotdef, "@ROBOTS@", robots);
  replaceAll(robotdef, "@BASE_PORT@", std::to_string(options_.base_port));
  replaceAll(robotdef, "@MODE@", options_.synchronous ? "sync" : "timed");
  replaceAll(robotdef, "@ACTIONS@", options_.strict_actions ? "strict" : "stock");
  replaceAll(robotdef, "@CLIENT_TIMEOUT@", formatNumber(options_.client_timeout_s));
  replaceAll(robotdef, "@CLIENT_GONE@", formatNumber(options_.client_gone_s));
  replaceAll(robotdef, "@BIND_ADDRESS@", options_.bind_address);
  writeFile(run / "data" / "drivers" / kModule / (std::string(kModule) + ".xml"), robotdef);
}

void TorcsLauncher::checkPortsFree() const {
  for (int i = 0; i < options_.cars; ++i) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) throw TorcsLaunchError(std::string("TorcsLauncher: socket(): ") + std::strerror(errno));
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port(i)));
    inet_pton(AF_INET, options_.bind_address.c_str(), &addr.sin_addr);
    const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    const int err = errno;
    ::close(fd);
    if (!ok)
      throw TorcsLaunchError("TorcsLauncher: UDP port " + std::to_string(port(i)) + " on " +
                             options_.bind_address + " is not free (" + std::strerror(err) +
                             "); another TORCS instance? Choose another base_port.");
  }
}

void TorcsLauncher::start() {
  if (isRunning())
    throw TorcsLaunchError("TorcsLauncher: torcs-bin is already running (pid " + std::to_string(pid_) + ")");
  prepareRunDir();
  writeRaceFiles();
  checkPortsFree();
  if (options_.graphics && envOr("DISPLAY").empty())
    throw TorcsLaunchError("TorcsLauncher: graphics requested but $DISPLAY is not set");

  const fs::path run(run_dir_);
  const std::string bin = (fs::path(options_.torcs_lib_dir) / "torcs-bin").string();
  std::vector<std::string> args = {bin,
                                   "-l",
                                   (run / "local").string() + "/",
                                   "-L",
                                   (run / "lib").string() + "/",
                                   "-D",
                                   (run / "data").string() + "/"};
  if (!options_.graphics) {
    args.push_back("-r");
    args.push_back((run / "race.xml").string());
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string libpath = (fs::path(options_.torcs_lib_dir) / "lib").string() +
                              (envOr("LD_LIBRARY_PATH").empty() ? "" : ":" + envOr("LD_LIBRARY_PATH"));
  const std::string data_dir = (run / "data").string();
  const std::string log = logPath();
  // The child's environment, built here: after fork() in a process that may have other
  // threads only async-signal-safe calls are allowed (no setenv, no malloc). The module's
  // parameters come from the robotdef we wrote; inherited RCBC_SCR_* overrides would
  // silently change ports or modes, so they are dropped.
  std::vector<std::string> env_strings;
  for (char** e = environ; e && *e; ++e) {
    const std::string kv(*e);
    if (kv.rfind("RCBC_SCR_", 0) == 0 || kv.rfind("LD_LIBRARY_PATH=", 0) == 0) continue;
    env_strings.push_back(kv);
  }
  env_strings.push_back("LD_LIBRARY_PATH=" + libpath);
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);

  // exec failures come back through a close-on-exec pipe.
  int pipefd[2];
  if (pipe2(pipefd, O_CLOEXEC) != 0)
    throw TorcsLaunchError(std::string("TorcsLauncher: pipe2(): ") + std::strerror(errno));
  const bool die_with_parent = options_.die_with_parent;
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  if (options_.cpu >= 0) CPU_SET(options_.cpu, &cpus);
  const pid_t parent = getpid();
  const pid_t child = fork();
  if (child < 0) {
    ::close(pipefd[0]);
    ::close(pipefd[1]);
    throw TorcsLaunchError(std::string("TorcsLauncher: fork(): ") + std::strerror(errno));
  }
  if (child == 0) {
    // Child: only async-signal-safe calls until exec; everything was prepared before fork.
    ::close(pipefd[0]);
    setpgid(0, 0);  // own process group: stop() can signal the whole group
    if (options_.cpu >= 0 && sched_setaffinity(0, sizeof cpus, &cpus) != 0) {
      const int err = errno;
      (void)!::write(pipefd[1], &err, sizeof err);
      _exit(127);
    }
    if (die_with_parent) {
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(127);  // the parent died before prctl
    }
    int err = 0;
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) {
      dup2(devnull, STDIN_FILENO);
      ::close(devnull);
    }
    if (chdir(data_dir.c_str()) != 0) {
      err = errno;
    } else {
      execve(argv[0], argv.data(), envp.data());
      err = errno;
    }
    (void)!::write(pipefd[1], &err, sizeof err);
    _exit(127);
  }
  setpgid(child, child);  // also here: stop() may signal the group before the child runs
  ::close(pipefd[1]);
  int child_err = 0;
  ssize_t got;
  do {
    got = ::read(pipefd[0], &child_err, sizeof child_err);
  } while (got < 0 && errno == EINTR);
  ::close(pipefd[0]);
  if (got == static_cast<ssize_t>(sizeof child_err)) {
    int status = 0;
    waitpid(child, &status, 0);
    throw TorcsLaunchError("TorcsLauncher: cannot execute " + bin + ": " + std::strerror(child_err));
  }
  pid_ = child;
  last_exit_ = TorcsExit{};
  ++launches_;
}

void TorcsLauncher::reap(int status) {
  last_exit_ = TorcsExit{};
  if (WIFEXITED(status)) {
    last_exit_.exited = true;
    last_exit_.code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    last_exit_.signaled = true;
    last_exit_.signal = WTERMSIG(status);
  }
  pid_ = -1;
}

bool TorcsLauncher::isRunning() {
  if (pid_ <= 0) return false;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == 0) return true;
  if (r == pid_) {
    reap(status);
  } else {
    pid_ = -1;  // ECHILD: someone else reaped it
  }
  return false;
}

bool TorcsLauncher::waitForExit(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (isRunning()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

void TorcsLauncher::stop(double grace_s) {
  if (!isRunning()) return;
  ::kill(-pid_, SIGTERM);  // the process group set up in start()
  ::kill(pid_, SIGTERM);
  if (waitForExit(grace_s)) return;
  ::kill(-pid_, SIGKILL);
  ::kill(pid_, SIGKILL);
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  reap(status);
}

void TorcsLauncher::relaunch() {
  stop();
  start();
}

std::string TorcsLauncher::logTail(std::size_t bytes) const {
  std::ifstream in(logPath(), std::ios::binary);
  if (!in) return {};
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from =
      size > static_cast<std::streamoff>(bytes) ? size - static_cast<std::streamoff>(bytes) : 0;
  in.seekg(from);
  std::string s(static_cast<std::size_t>(size - from), '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

}  // namespace rcbc::torcs
