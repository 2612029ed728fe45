#pragma once
// Replay of a fuzz target's corpus as a gtest: every input goes through the target built with
// the project's compiler, so the kept crash inputs run with each test build, with or without
// libFuzzer.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

// Feeds `bytes` to the fuzz target; an exception out of it fails the test, naming `what`.
inline void feedFuzzTarget(const std::string& bytes, const std::string& what) {
  try {
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": " << e.what();
  }
}

// Feeds every regular file of `dir` to the fuzz target; returns how many there were.
inline int replayCorpus(const std::filesystem::path& dir) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    feedFuzzTarget(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()),
                   entry.path().filename().string());
    ++files;
  }
  return files;
}
