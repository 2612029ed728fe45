// Fuzz target for the checkpoint loader: Checkpoint::parse (what Checkpoint::load runs on a
// file's bytes) and Policy::load (what policy_node and trainer_node's ~init_checkpoint run on
// the result). Every input must either be refused with a std::runtime_error or
// std::invalid_argument naming the checkpoint, or load into a checkpoint that survives a
// serialize/parse round trip unchanged. Any other exception, a crash, a sanitizer report or a
// huge allocation is a bug.
//
// Each input is tried twice: as a file image as it is (magic, header fields, CRC), and as a
// body behind a header made valid for it (the counts are its first two bytes; the right size
// and CRC), so that the fuzzer also reaches the body parser and Policy::load, which a random
// CRC would almost always hide. libFuzzer: see test/fuzz/CMakeLists.txt; the corpus replay runs
// as an ordinary test (checkpoint_fuzz_replay_test.cpp).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/rl/actor_critic.h"

namespace {

constexpr const char* kName = "fuzz-input";

[[noreturn]] void fail(const std::string& what) {
#ifdef RCBC_FUZZ_REPLAY
  throw std::logic_error(what);  // the replay test reports it with the input's file name
#else
  std::fprintf(stderr, "checkpoint_loader_fuzz: invariant violated: %s\n", what.c_str());
  std::abort();
#endif
}

void expectNamed(const std::exception& e, const char* kind) {
  const std::string msg = e.what();
  if (msg.find(kName) == std::string::npos)
    fail(std::string(kind) + " without the checkpoint's name: " + msg.substr(0, 300));
}

bool sameTensor(const rcbc::nn::Tensor& a, const rcbc::nn::Tensor& b) {
  return a.rows == b.rows && a.cols == b.cols && a.data.size() == b.data.size() &&
         (a.data.empty() || std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(double)) == 0);
}

void checkPolicy(const rcbc::nn::Checkpoint& cp, const std::string& prefix) {
  try {
    const rcbc::rl::Policy policy = rcbc::rl::Policy::load(cp, prefix);
    if (policy.observationSize() < 1 || policy.actionSize() < 1) fail("a loaded policy has an empty space");
    if (policy.normalizer().size() != policy.observationSize())
      fail("a loaded policy's normaliser does not match its observation size");
    // One forward pass: the loaded network must be usable as loaded.
    (void)policy.actDeterministic(Eigen::VectorXd::Zero(policy.observationSize()));
  } catch (const std::runtime_error& e) {
    expectNamed(e, "a policy load error");
  } catch (const std::invalid_argument& e) {
    expectNamed(e, "a policy load error (invalid_argument)");
  } catch (const std::logic_error& e) {
    fail(std::string("Policy::load threw a logic_error: ") + e.what());
  } catch (const std::exception& e) {
    fail(std::string("Policy::load threw an unexpected exception: ") + e.what());
  }
}

void checkImage(const std::string& bytes) {
  rcbc::nn::Checkpoint cp;
  try {
    cp = rcbc::nn::Checkpoint::parse(bytes, kName);
  } catch (const std::runtime_error& e) {
    expectNamed(e, "a parse error");
    return;
  } catch (const std::exception& e) {
    fail(std::string("Checkpoint::parse threw an unexpected exception: ") + e.what());
  }
  for (const auto& [name, t] : cp.tensors()) {
    if (t.rows < 0 || t.cols < 0 ||
        static_cast<std::uint64_t>(t.rows) * static_cast<std::uint64_t>(t.cols) != t.data.size())
      fail("tensor '" + name + "' has an inconsistent shape");
  }
  rcbc::nn::Checkpoint again;
  try {
    again = rcbc::nn::Checkpoint::parse(cp.serialize(), kName);
  } catch (const std::exception& e) {
    fail(std::string("a parsed checkpoint does not parse again after serialize: ") + e.what());
  }
  if (again.metadata() != cp.metadata()) fail("metadata changed in a serialize/parse round trip");
  if (again.tensors().size() != cp.tensors().size()) fail("tensor count changed in a round trip");
  for (const auto& [name, t] : cp.tensors()) {
    const auto it = again.tensors().find(name);
    if (it == again.tensors().end() || !sameTensor(it->second, t))
      fail("tensor '" + name + "' changed in a round trip");
  }
  checkPolicy(cp, "policy/");
  checkPolicy(cp, "");
}

void putU32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFU));
}
void putU64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFU));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  checkImage(bytes);
  if (size >= 2) {
    // The rest of the input as a body behind a valid header (version 1).
    const std::string body = bytes.substr(2);
    std::string image = "RCBCCKPT";
    putU32(image, rcbc::nn::Checkpoint::kVersion);
    putU32(image, data[0]);  // metadata entries
    putU32(image, data[1]);  // tensors
    putU64(image, body.size());
    putU32(image, rcbc::nn::crc32(body.data(), body.size()));
    checkImage(image + body);
  }
  return 0;
}
