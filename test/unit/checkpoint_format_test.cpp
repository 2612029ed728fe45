#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>

#include "rcbc/nn/checkpoint.h"

namespace {

std::string tempPath(const std::string& name) { return ::testing::TempDir() + "rcbc_ckpt_" + name; }

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void writeAll(const std::string& path, const std::string& data) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
}

rcbc::nn::Checkpoint sample() {
  rcbc::nn::Checkpoint cp;
  cp.setMeta("algorithm", "rcbc");
  cp.setMeta("alpha", 0.8);
  Eigen::MatrixXd m(2, 3);
  m << 1, 2, 3, 4, 5, 6;
  cp.addTensor("w", m);
  cp.addTensor("v", Eigen::VectorXf::LinSpaced(5, 0.f, 1.f));
  cp.addScalar("count", 42.0);
  return cp;
}

void expectLoadError(const std::string& path, const std::string& needle) {
  try {
    rcbc::nn::Checkpoint::load(path);
    FAIL() << "no error for " << needle;
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

}  // namespace

TEST(CheckpointFormatTest, RoundTrip) {
  const std::string path = tempPath("roundtrip.ckpt");
  sample().save(path);
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());  // renamed away
  const auto cp = rcbc::nn::Checkpoint::load(path);
  EXPECT_EQ(cp.meta("algorithm"), "rcbc");
  EXPECT_DOUBLE_EQ(cp.metaDouble("alpha"), 0.8);
  const auto& w = cp.tensor("w", 2, 3);
  EXPECT_EQ(w.matrix()(1, 2), 6.0);
  EXPECT_EQ(w.matrix()(0, 1), 2.0);
  EXPECT_EQ(cp.tensor("v").rows, 5);
  EXPECT_DOUBLE_EQ(cp.scalar("count"), 42.0);
  EXPECT_EQ(cp.path(), path);
  std::remove(path.c_str());
}

TEST(CheckpointFormatTest, CrcMatchesZlibValue) {
  // Standard check value of CRC-32/IEEE.
  EXPECT_EQ(rcbc::nn::crc32("123456789", 9), 0xCBF43926U);
}

// The table-driven CRC-32 that wrote the checkpoints before zlib's was used (polynomial
// 0xEDB88320, reflected, initial and final XOR 0xFFFFFFFF), one bit at a time.
std::uint32_t bitwiseCrc32(const std::string& data, std::uint32_t crc = 0) {
  crc = ~crc;
  for (unsigned char byte : data) {
    crc ^= byte;
    for (int k = 0; k < 8; ++k) crc = (crc & 1U) ? 0xEDB88320U ^ (crc >> 1) : crc >> 1;
  }
  return ~crc;
}

TEST(CheckpointFormatTest, CrcIsThePolynomialOfTheEarlierFiles) {
  std::string data;
  for (int i = 0; i < 5000; ++i) {
    data.push_back(static_cast<char>((i * 7919 + i / 13) & 0xFF));
    if (i % 997 == 0) {
      EXPECT_EQ(rcbc::nn::crc32(data.data(), data.size()), bitwiseCrc32(data)) << i;
    }
  }
  // Chained over two pieces, as a stream would be.
  const std::uint32_t first = rcbc::nn::crc32(data.data(), 1234);
  EXPECT_EQ(rcbc::nn::crc32(data.data() + 1234, data.size() - 1234, first), bitwiseCrc32(data));
  EXPECT_EQ(rcbc::nn::crc32("", 0), 0U);
}

TEST(CheckpointFormatTest, ShippedCheckpointsWrittenBeforeStillLoad) {
  // Files written by the earlier, hand-written CRC: their stored checksums must still verify.
  for (const std::string name : {"test/data/torcs_lap_policy.ckpt", "test/fuzz/corpus/checkpoint/tiny.ckpt",
                                 "test/fuzz/corpus/checkpoint/trainer_gridworld_ppo.ckpt",
                                 "test/fuzz/corpus/checkpoint/policy_box_alpha_conditioned.ckpt"}) {
    SCOPED_TRACE(name);
    const std::string path = std::string(RCBC_SOURCE_DIR) + "/" + name;
    EXPECT_NO_THROW(rcbc::nn::Checkpoint::load(path));
  }
}

TEST(CheckpointFormatTest, MissingFileNamesTheReason) {
  expectLoadError(tempPath("does_not_exist.ckpt"), "cannot open it for reading: No such file or directory");
}

TEST(CheckpointFormatTest, RejectsTruncatedFile) {
  const std::string path = tempPath("truncated.ckpt");
  sample().save(path);
  const std::string data = readAll(path);
  writeAll(path, data.substr(0, data.size() - 7));
  expectLoadError(path, "truncated");
  writeAll(path, data.substr(0, 10));
  expectLoadError(path, "truncated");
  std::remove(path.c_str());
}

TEST(CheckpointFormatTest, RejectsBitFlip) {
  const std::string path = tempPath("flipped.ckpt");
  sample().save(path);
  std::string data = readAll(path);
  data[data.size() - 3] ^= 0x10;
  writeAll(path, data);
  expectLoadError(path, "checksum");
  std::remove(path.c_str());
}

TEST(CheckpointFormatTest, RejectsBadMagicVersionAndMissingFile) {
  const std::string path = tempPath("magic.ckpt");
  sample().save(path);
  std::string data = readAll(path);
  std::string bad = data;
  bad[0] = 'X';
  writeAll(path, bad);
  expectLoadError(path, "magic");
  bad = data;
  bad[8] = 9;  // version
  writeAll(path, bad);
  expectLoadError(path, "version");
  std::remove(path.c_str());
  expectLoadError(path, "cannot open");
}

TEST(CheckpointFormatTest, ShapeMismatchNamesFileAndTensor) {
  const std::string path = tempPath("shape.ckpt");
  sample().save(path);
  const auto cp = rcbc::nn::Checkpoint::load(path);
  try {
    cp.tensor("w", 3, 2);
    FAIL();
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("'w'"), std::string::npos) << msg;
  }
  EXPECT_THROW(cp.tensor("nope"), std::runtime_error);
  EXPECT_THROW(cp.meta("nope"), std::runtime_error);
  std::remove(path.c_str());
}

TEST(CheckpointFormatTest, HugeShapeRejectedBeforeAllocation) {
  // A well-formed file (correct size and CRC) whose tensor claims 2^40 x 2^20 values.
  std::string body;
  auto u32 = [](std::string& s, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  };
  auto u64 = [](std::string& s, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  };
  u32(body, 1);
  body += "x";
  u64(body, 1ULL << 40);
  u64(body, 1ULL << 20);
  body += std::string(16, '\0');
  std::string file = "RCBCCKPT";
  u32(file, 1);
  u32(file, 0);
  u32(file, 1);
  u64(file, body.size());
  u32(file, rcbc::nn::crc32(body.data(), body.size()));
  file += body;
  const std::string path = tempPath("huge.ckpt");
  writeAll(path, file);
  expectLoadError(path, "exceeds the file size");
  std::remove(path.c_str());
}

TEST(CheckpointFormatTest, EverySingleBitFlipOrTruncationIsACleanError) {
  const std::string path = tempPath("every_flip.ckpt");
  sample().save(path);
  const std::string data = readAll(path);
  int rejected = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    for (int bit : {0, 7}) {
      std::string bad = data;
      bad[i] = static_cast<char>(bad[i] ^ (1 << bit));
      writeAll(path, bad);
      try {
        rcbc::nn::Checkpoint::load(path);
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        ++rejected;
      }
    }
  }
  // Every byte is covered by the magic, a checked header field or the CRC.
  EXPECT_EQ(rejected, static_cast<int>(2 * data.size()));
  for (std::size_t n = 0; n < data.size(); n += 3) {
    writeAll(path, data.substr(0, n));
    EXPECT_THROW(rcbc::nn::Checkpoint::load(path), std::runtime_error) << n;
  }
  std::remove(path.c_str());
}
