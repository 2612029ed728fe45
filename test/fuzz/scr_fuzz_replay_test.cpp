// Feeds every file of the SCR seed corpus (and every crash input kept there) to the fuzz
// target, so the corpus runs with each test build, with or without libFuzzer.
#include <gtest/gtest.h>

#include <filesystem>

#include "corpus_replay.h"

TEST(ScrParserFuzzCorpus, EveryInputKeepsTheInvariants) {
  const std::filesystem::path dir = RCBC_FUZZ_CORPUS_DIR;
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  const int files = replayCorpus(dir);
  EXPECT_GE(files, 10) << "the seed corpus in " << dir << " looks incomplete";
}
