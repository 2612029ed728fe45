// Checkpoint saves that fail half-way, with the kernel's own errors: a file size limit
// (RLIMIT_FSIZE in a child process, SIGXFSZ ignored, so write() returns EFBIG) and a full
// device (<file>.tmp is a symlink to /dev/full, so write() returns ENOSPC). The previous
// checkpoint must stay byte-for-byte intact and loadable, no <file>.tmp may be left behind, and
// the error must name the file and the reason. (Truncation and bit flips of a written file:
// checkpoint_format_test.)
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "rcbc/nn/checkpoint.h"

namespace fs = std::filesystem;

namespace {

fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() / ("rcbc_ckpt_faults_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string readAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

rcbc::nn::Checkpoint checkpointOf(int values, double fill) {
  rcbc::nn::Checkpoint cp;
  cp.setMeta("algorithm", "rcbc");
  cp.addTensor("policy/parameters", Eigen::VectorXd::Constant(values, fill));
  return cp;
}

// Runs `save` in a child process whose files may not grow beyond `limit` bytes. Returns the
// child's error message ("" if the save succeeded), and its exit status in *status.
std::string saveUnderFileSizeLimit(const rcbc::nn::Checkpoint& cp, const std::string& path, rlim_t limit,
                                   int* status) {
  int fds[2];
  if (::pipe(fds) != 0) return "pipe failed";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    std::signal(SIGXFSZ, SIG_IGN);  // so write() fails with EFBIG instead of killing the process
    const rlimit lim{limit, limit};
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) ::_exit(4);
    int code = 3;  // no error: the limit did not bite
    std::string msg;
    try {
      cp.save(path);
    } catch (const std::runtime_error& e) {
      msg = e.what();
      code = 0;
    }
    if (::write(fds[1], msg.data(), msg.size()) < 0) code = 5;
    ::_exit(code);
  }
  ::close(fds[1]);
  std::string msg;
  char buf[512];
  ssize_t n = 0;
  while ((n = ::read(fds[0], buf, sizeof(buf))) > 0) msg.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  ::waitpid(pid, status, 0);
  return msg;
}

}  // namespace

TEST(CheckpointFaults, FileSizeLimitDuringSaveKeepsThePreviousCheckpoint) {
  const fs::path path = tempDir() / "limit.ckpt";
  const rcbc::nn::Checkpoint previous = checkpointOf(100, 1.5);  // ~1 KB
  previous.save(path.string());
  const std::string before = readAll(path);

  const rcbc::nn::Checkpoint bigger = checkpointOf(100000, -2.0);  // ~800 KB, over the 64 KB limit
  int status = 0;
  const std::string msg = saveUnderFileSizeLimit(bigger, path.string(), 64 * 1024, &status);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << "3: the save succeeded despite the limit; 4/5: child set-up failed";
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("File too large"), std::string::npos) << msg;
  EXPECT_NE(msg.find("the previous checkpoint '" + path.string() + "' is unchanged"), std::string::npos)
      << msg;

  EXPECT_EQ(readAll(path), before);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  const auto loaded = rcbc::nn::Checkpoint::load(path.string());
  EXPECT_EQ(loaded.tensor("policy/parameters", 100, 1).data[99], 1.5);

  // The same save without the limit works (the failure left nothing in the way).
  bigger.save(path.string());
  EXPECT_EQ(rcbc::nn::Checkpoint::load(path.string()).tensor("policy/parameters", 100000, 1).data[0], -2.0);
  fs::remove_all(path.parent_path());
}

TEST(CheckpointFaults, FullDeviceDuringSaveKeepsThePreviousCheckpoint) {
  ASSERT_TRUE(fs::exists("/dev/full"));
  const fs::path path = tempDir() / "full.ckpt";
  checkpointOf(10, 7.0).save(path.string());
  const std::string before = readAll(path);
  // The temporary file lands on a device that is always full.
  fs::create_symlink("/dev/full", path.string() + ".tmp");
  try {
    checkpointOf(1000, 8.0).save(path.string());
    FAIL() << "a save to a full device succeeded";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("No space left on device"), std::string::npos) << msg;
    EXPECT_NE(msg.find("disk full"), std::string::npos) << msg;
    EXPECT_NE(msg.find("is unchanged"), std::string::npos) << msg;
  }
  EXPECT_EQ(readAll(path), before);
  EXPECT_FALSE(fs::exists(fs::symlink_status(path.string() + ".tmp")));  // cleaned up
  EXPECT_EQ(rcbc::nn::Checkpoint::load(path.string()).tensor("policy/parameters", 10, 1).data[0], 7.0);
  fs::remove_all(path.parent_path());
}

TEST(CheckpointFaults, FailedFirstSaveSaysNothingWasWritten) {
  const fs::path path = tempDir() / "first.ckpt";
  int status = 0;
  const std::string msg = saveUnderFileSizeLimit(checkpointOf(100000, 1.0), path.string(), 4096, &status);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NE(msg.find("nothing was written under '" + path.string() + "'"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  fs::remove_all(path.parent_path());
}

TEST(CheckpointFaults, UnwritableDirectoryIsAClearError) {
  try {
    checkpointOf(1, 0.0).save("/nonexistent_dir/run.ckpt");
    FAIL();
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("/nonexistent_dir/run.ckpt.tmp"), std::string::npos) << msg;
    EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
  }
}

TEST(CheckpointFaults, ParseMatchesLoadAndSerializeMatchesSave) {
  const fs::path path = tempDir() / "parse.ckpt";
  const auto cp = checkpointOf(5, 3.25);
  cp.save(path.string());
  EXPECT_EQ(readAll(path), cp.serialize());
  const auto parsed = rcbc::nn::Checkpoint::parse(cp.serialize(), "in-memory");
  EXPECT_EQ(parsed.path(), "in-memory");
  EXPECT_EQ(parsed.tensor("policy/parameters", 5, 1).data[4], 3.25);
  try {
    rcbc::nn::Checkpoint::parse(cp.serialize().substr(0, 40), "cut-short");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint 'cut-short': truncated"), std::string::npos) << e.what();
  }
  fs::remove_all(path.parent_path());
}

TEST(CheckpointFaults, ControlCharactersInTextAreRefusedOnBothSides) {
  rcbc::nn::Checkpoint cp = checkpointOf(1, 0.0);
  cp.setMeta("note", std::string("a\0b", 3));
  EXPECT_THROW(cp.serialize(), std::invalid_argument);
  cp.setMeta("note", "tabs\tand\nnewlines are text");
  const std::string image = cp.serialize();
  EXPECT_EQ(rcbc::nn::Checkpoint::parse(image, "text").meta("note"), "tabs\tand\nnewlines are text");
  // The same file with the tab turned into a NUL (and the CRC made to match again).
  std::string body = image.substr(32);
  body[body.find("tabs\t") + 4] = '\0';
  std::string bad = image.substr(0, 28);
  const std::uint32_t crc = rcbc::nn::crc32(body.data(), body.size());
  for (int i = 0; i < 4; ++i) bad.push_back(static_cast<char>((crc >> (8 * i)) & 0xFFU));
  try {
    rcbc::nn::Checkpoint::parse(bad + body, "with-nul");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "checkpoint 'with-nul': corrupt: metadata value of 'note' holds the control character 0"),
              std::string::npos)
        << e.what();
  }
}
