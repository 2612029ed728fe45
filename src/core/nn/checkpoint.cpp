#include "rcbc/nn/checkpoint.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rcbc::nn {

namespace {

constexpr char kMagic[8] = {'R', 'C', 'B', 'C', 'C', 'K', 'P', 'T'};
constexpr std::size_t kHeaderSize = 8 + 4 + 4 + 4 + 8 + 4;

void putU32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFU));
}
void putU64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFU));
}
void putString(std::string& out, const std::string& s) {
  putU32(out, static_cast<std::uint32_t>(s.size()));
  out += s;
}

// Keys, values and names are text: the first byte that is a control character other than
// tab, line feed and carriage return (a NUL above all, which would cut every error message
// quoting the text), or -1.
int firstControlCharacter(const std::string& s) {
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F) return c;
  }
  return -1;
}

// Bounds-checked little-endian reader over the body; every failure names the file.
class Reader {
 public:
  Reader(const std::string& data, const std::string& path) : data_(data), path_(path) {}
  std::size_t left() const { return data_.size() - pos_; }
  void need(std::uint64_t n, const std::string& what) const {
    if (n > left()) {
      fail("truncated or corrupt: " + what + " needs " + std::to_string(n) + " bytes, only " +
           std::to_string(left()) + " left");
    }
  }
  std::uint32_t u32(const std::string& what) {
    need(4, what);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(static_cast<unsigned char>(data_[pos_ + i])) << (8 * i);
    pos_ += 4;
    return v;
  }
  std::uint64_t u64(const std::string& what) {
    need(8, what);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(data_[pos_ + i])) << (8 * i);
    pos_ += 8;
    return v;
  }
  std::string str(const std::string& what) {
    const std::uint32_t n = u32(what + " length");
    need(n, what);
    std::string s = data_.substr(pos_, n);
    if (const int c = firstControlCharacter(s); c >= 0)
      fail("corrupt: " + what + " holds the control character " + std::to_string(c));
    pos_ += n;
    return s;
  }
  void doubles(double* out, std::size_t n) {
    if (n == 0) return;  // out may be null for an empty tensor (memcpy must not see it)
    std::memcpy(out, data_.data() + pos_, n * sizeof(double));
    pos_ += n * sizeof(double);
  }
  [[noreturn]] void fail(const std::string& msg) const {
    throw std::runtime_error("checkpoint '" + path_ + "': " + msg);
  }

 private:
  const std::string& data_;
  const std::string& path_;
  std::size_t pos_ = 0;
};

// Writes the bytes to "<path>.tmp", flushes it to the disk and renames it over <path>.
// On any failure the temporary file is removed and <path> is left as it was (the previous
// checkpoint stays loadable); the error names both files and the system's reason (e.g.
// "No space left on device", "File too large").
void writeFileAtomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  auto fail = [&](const std::string& what, int err) {
    std::string msg = "checkpoint '" + path + "': " + what + " '" + tmp + "' failed: " + std::strerror(err);
    if (err == ENOSPC || err == EFBIG || err == EDQUOT) msg += " (disk full or file size limit)";
    struct stat st {};
    msg += ::stat(path.c_str(), &st) == 0 ? "; the previous checkpoint '" + path + "' is unchanged"
                                          : "; nothing was written under '" + path + "'";
    throw std::runtime_error(msg);
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("opening", errno);
  auto writeAll = [&](const std::string& data) {
    std::size_t done = 0;
    while (done < data.size()) {
      const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const int err = n < 0 ? errno : ENOSPC;  // a write of 0 bytes: no room left
        ::close(fd);
        ::unlink(tmp.c_str());
        fail("writing", err);
      }
      done += static_cast<std::size_t>(n);
    }
  };
  writeAll(bytes);
  // The data must be on the disk before the rename makes it the checkpoint: otherwise a power
  // loss right after the rename can leave an empty file under the real name.
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    fail("flushing", err);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail("closing", err);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error("checkpoint '" + path + "': cannot rename '" + tmp +
                             "' to it: " + std::strerror(err));
  }
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
  return static_cast<std::uint32_t>(::crc32_z(crc, static_cast<const Bytef*>(data), size));
}

std::string Checkpoint::where() const {
  return path_.empty() ? std::string() : " in checkpoint '" + path_ + "'";
}

void Checkpoint::setMeta(const std::string& key, double value) {
  std::ostringstream s;
  s.precision(17);
  s << value;
  metadata_[key] = s.str();
}

const std::string& Checkpoint::meta(const std::string& key) const {
  const auto it = metadata_.find(key);
  if (it == metadata_.end()) throw std::runtime_error("metadata key '" + key + "' missing" + where());
  return it->second;
}

double Checkpoint::metaDouble(const std::string& key) const {
  const std::string& v = meta(key);
  try {
    std::size_t used = 0;
    const double d = std::stod(v, &used);
    if (used != v.size()) throw std::invalid_argument(v);
    return d;
  } catch (const std::exception&) {
    throw std::runtime_error("metadata key '" + key + "' is not a number ('" + v + "')" + where());
  }
}

void Checkpoint::addScalar(const std::string& name, double value) {
  Tensor t;
  t.rows = 1;
  t.cols = 1;
  t.data = {value};
  tensors_[name] = std::move(t);
}

const Tensor& Checkpoint::tensor(const std::string& name, std::int64_t rows, std::int64_t cols) const {
  const auto it = tensors_.find(name);
  if (it == tensors_.end()) throw std::runtime_error("tensor '" + name + "' missing" + where());
  const Tensor& t = it->second;
  if ((rows >= 0 && t.rows != rows) || (cols >= 0 && t.cols != cols)) {
    throw std::runtime_error("tensor '" + name + "' has shape " + std::to_string(t.rows) + "x" +
                             std::to_string(t.cols) + ", expected " +
                             (rows >= 0 ? std::to_string(rows) : std::string("*")) + "x" +
                             (cols >= 0 ? std::to_string(cols) : std::string("*")) + where());
  }
  return t;
}

double Checkpoint::scalar(const std::string& name) const { return tensor(name, 1, 1).data[0]; }

std::string Checkpoint::serialize() const {
  auto text = [](const std::string& what, const std::string& s) {
    if (firstControlCharacter(s) >= 0)
      throw std::invalid_argument("checkpoint: " + what +
                                  " holds a control character, which load() would refuse");
  };
  for (const auto& [key, value] : metadata_) {
    text("metadata key", key);
    text("metadata value of '" + key + "'", value);
  }
  for (const auto& entry : tensors_) text("tensor name", entry.first);
  std::string body;
  for (const auto& [key, value] : metadata_) {
    putString(body, key);
    putString(body, value);
  }
  for (const auto& [name, t] : tensors_) {
    putString(body, name);
    putU64(body, static_cast<std::uint64_t>(t.rows));
    putU64(body, static_cast<std::uint64_t>(t.cols));
    body.append(reinterpret_cast<const char*>(t.data.data()), t.data.size() * sizeof(double));
  }
  std::string header(kMagic, sizeof(kMagic));
  putU32(header, kVersion);
  putU32(header, static_cast<std::uint32_t>(metadata_.size()));
  putU32(header, static_cast<std::uint32_t>(tensors_.size()));
  putU64(header, body.size());
  putU32(header, crc32(body.data(), body.size()));
  return header + body;
}

void Checkpoint::save(const std::string& path) const { writeFileAtomically(path, serialize()); }

Checkpoint Checkpoint::load(const std::string& path) {
  errno = 0;
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    const int err = errno;
    throw std::runtime_error("checkpoint '" + path + "': cannot open it for reading: " +
                             (err ? std::strerror(err) : "unknown reason"));
  }
  const std::streamoff file_size = in.tellg();
  if (file_size < 0) throw std::runtime_error("checkpoint '" + path + "': cannot determine its size");
  in.seekg(0);
  std::string bytes(static_cast<std::size_t>(file_size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(file_size));
  if (!in) throw std::runtime_error("checkpoint '" + path + "': read error");
  return parse(bytes, path);
}

Checkpoint Checkpoint::parse(const std::string& bytes, const std::string& path) {
  auto fail = [&](const std::string& msg) -> void {
    throw std::runtime_error("checkpoint '" + path + "': " + msg);
  };
  if (bytes.size() < kHeaderSize) {
    fail("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the " +
         std::to_string(kHeaderSize) + "-byte header");
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) fail("not an rcbc checkpoint (bad magic)");
  const std::string header = bytes.substr(0, kHeaderSize);
  Reader h(header, path);
  h.u64("magic");
  const std::uint32_t version = h.u32("version");
  if (version != kVersion) {
    fail("unsupported format version " + std::to_string(version) + " (this build reads version " +
         std::to_string(kVersion) + ")");
  }
  const std::uint32_t n_meta = h.u32("metadata count");
  const std::uint32_t n_tensors = h.u32("tensor count");
  const std::uint64_t body_size = h.u64("body size");
  const std::uint32_t expected_crc = h.u32("checksum");
  const std::uint64_t actual_body = bytes.size() - kHeaderSize;
  if (body_size != actual_body) {
    fail(std::string(body_size > actual_body ? "truncated" : "trailing data") + ": header announces " +
         std::to_string(body_size) + " body bytes, file has " + std::to_string(actual_body));
  }
  const std::string body = bytes.substr(kHeaderSize);
  const std::uint32_t crc = crc32(body.data(), body.size());
  if (crc != expected_crc) fail("checksum mismatch (file corrupt)");

  Checkpoint cp;
  cp.path_ = path;
  Reader r(body, path);
  for (std::uint32_t i = 0; i < n_meta; ++i) {
    std::string key = r.str("metadata key");
    cp.metadata_[key] = r.str("metadata value of '" + key + "'");
  }
  for (std::uint32_t i = 0; i < n_tensors; ++i) {
    const std::string name = r.str("tensor name");
    const std::uint64_t rows = r.u64("rows of '" + name + "'");
    const std::uint64_t cols = r.u64("cols of '" + name + "'");
    // Shape against the bytes left BEFORE allocating (and without overflow).
    if (cols != 0 && rows > r.left() / sizeof(double) / cols) {
      r.fail("tensor '" + name + "' shape " + std::to_string(rows) + "x" + std::to_string(cols) +
             " exceeds the file size");
    }
    r.need(rows * cols * sizeof(double), "tensor '" + name + "' data");
    // An empty tensor may still claim a huge other dimension: beyond int32 it cannot come from
    // save() and would turn negative as Tensor's int64.
    constexpr std::uint64_t kMaxDim = 0x7FFFFFFFULL;
    if (rows > kMaxDim || cols > kMaxDim) {
      r.fail("tensor '" + name + "' shape " + std::to_string(rows) + "x" + std::to_string(cols) +
             " is implausible (corrupt file)");
    }
    Tensor t;
    t.rows = static_cast<std::int64_t>(rows);
    t.cols = static_cast<std::int64_t>(cols);
    t.data.resize(rows * cols);
    r.doubles(t.data.data(), t.data.size());
    cp.tensors_[name] = std::move(t);
  }
  if (r.left() != 0) r.fail(std::to_string(r.left()) + " unexpected bytes after the last tensor");
  return cp;
}

}  // namespace rcbc::nn
