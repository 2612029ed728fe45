#pragma once
// A checkpoint: named float64 tensors (rows x cols, column-major) plus key/value string
// metadata (algorithm, env name, observation/action spec, alpha, alpha-conditioned flag, ...).
//
// File format (little-endian), version 1:
//   header  : magic "RCBCCKPT" (8 bytes) | u32 version | u32 metadata count | u32 tensor count
//             | u64 body size | u32 CRC-32 (IEEE) of the body
//   body    : metadata entries  (u32 key length, key bytes, u32 value length, value bytes)
//             tensor entries    (u32 name length, name bytes, u64 rows, u64 cols, rows*cols f64)
// Keys, values and tensor names are text: a control character other than tab, LF and CR is
// refused by load() as corruption and by save() as std::invalid_argument.
// The body size is checked against the file size before the body is read, and every length
// and shape against the bytes left before anything is allocated, so a corrupt file cannot
// request a huge allocation. save() writes "<file>.tmp", fsyncs it and renames it over <file>
// (atomic on POSIX), so a crash or a full disk never leaves a half-written checkpoint under the
// real name.
// Every problem is a std::runtime_error whose message names the file and the problem.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace rcbc::nn {

struct Tensor {
  std::int64_t rows = 0;
  std::int64_t cols = 0;
  std::vector<double> data;  // column-major, rows * cols

  Eigen::Map<const Eigen::MatrixXd> matrix() const {
    return Eigen::Map<const Eigen::MatrixXd>(data.data(), rows, cols);
  }
};

class Checkpoint {
 public:
  static constexpr std::uint32_t kVersion = 1;

  // Metadata.
  void setMeta(const std::string& key, const std::string& value) { metadata_[key] = value; }
  void setMeta(const std::string& key, double value);
  bool hasMeta(const std::string& key) const { return metadata_.count(key) != 0; }
  // Throws std::runtime_error naming the key (and the file, if loaded) when missing.
  const std::string& meta(const std::string& key) const;
  double metaDouble(const std::string& key) const;
  const std::map<std::string, std::string>& metadata() const { return metadata_; }

  // Tensors (a name added twice replaces the first). Any Eigen dense expression is accepted.
  template <typename Derived>
  void addTensor(const std::string& name, const Eigen::DenseBase<Derived>& value) {
    Tensor t;
    t.rows = value.rows();
    t.cols = value.cols();
    t.data.resize(static_cast<std::size_t>(t.rows * t.cols));
    Eigen::Map<Eigen::MatrixXd>(t.data.data(), t.rows, t.cols) = value.template cast<double>();
    tensors_[name] = std::move(t);
  }
  void addScalar(const std::string& name, double value);
  bool hasTensor(const std::string& name) const { return tensors_.count(name) != 0; }
  // Throws std::runtime_error naming the tensor (and the file) when missing, or, when
  // rows/cols >= 0 are given, when its shape differs.
  const Tensor& tensor(const std::string& name, std::int64_t rows = -1, std::int64_t cols = -1) const;
  double scalar(const std::string& name) const;
  const std::map<std::string, Tensor>& tensors() const { return tensors_; }

  // The file this checkpoint was loaded from (empty if built in memory).
  const std::string& path() const { return path_; }

  // Throws std::runtime_error naming <path>; the previous file under <path> is kept intact
  // when writing fails (e.g. a full disk), and no "<path>.tmp" is left behind.
  void save(const std::string& path) const;
  static Checkpoint load(const std::string& path);
  // The bytes of a checkpoint file, checked as load() checks a file; `path` only names it in
  // errors and in path(). (load() = read the file + parse(); the fuzz target calls it directly.)
  static Checkpoint parse(const std::string& bytes, const std::string& path);
  // The file image save() writes.
  std::string serialize() const;

 private:
  std::string where() const;  // " in checkpoint '<path>'" or ""
  std::map<std::string, std::string> metadata_;
  std::map<std::string, Tensor> tensors_;
  std::string path_;
};

// CRC-32 (IEEE 802.3, reflected): zlib's crc32, so checkpoints of every version stay readable.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace rcbc::nn
