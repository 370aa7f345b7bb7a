#include "tryon/core/binary_file.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"

namespace tryon {

BinaryFileWriter::BinaryFileWriter(const char (&magic)[8], std::uint32_t version) {
  put_bytes(magic, 8);
  put(version);
}

void BinaryFileWriter::put_string(const std::string& s) {
  put(static_cast<std::uint32_t>(s.size()));
  put_bytes(s.data(), s.size());
}

void BinaryFileWriter::write(const std::filesystem::path& path) {
  std::string bytes = bytes_;
  const std::uint64_t checksum = fnv1a64_bytes(bytes.data(), bytes.size());
  bytes.append(reinterpret_cast<const char*>(&checksum), sizeof checksum);
  write_file_atomically(path, bytes);
}

BinaryFileReader::BinaryFileReader(const std::filesystem::path& path, const char (&magic)[8], std::uint32_t version,
                                   const std::string& kind)
    : BinaryFileReader(read_file_to_string(path), path.string(), magic, version, kind) {}

BinaryFileReader::BinaryFileReader(std::string bytes, std::string name, const char (&magic)[8], std::uint32_t version,
                                   const std::string& kind)
    : BinaryFileReader(std::move(bytes), std::move(name), magic, version, version, kind) {}

BinaryFileReader::BinaryFileReader(std::string bytes, std::string name, const char (&magic)[8], std::uint32_t oldest,
                                   std::uint32_t newest, const std::string& kind)
    : data_(std::move(bytes)), name_(std::move(name)), kind_(kind) {
  if (data_.size() < 8 || std::memcmp(data_.data(), magic, 8) != 0)
    throw InvalidInput(name_ + ": not a tryon " + kind_ + " file (no " + std::string(magic, 8) + " header)");
  constexpr std::size_t kHeader = 8 + sizeof(std::uint32_t), kTrailer = sizeof(std::uint64_t);
  if (data_.size() < kHeader + kTrailer) throw InvalidInput(name_ + ": truncated " + kind_ + " file");
  std::uint32_t stored_version;
  std::memcpy(&stored_version, data_.data() + 8, sizeof stored_version);
  if (stored_version < oldest || stored_version > newest)
    throw InvalidInput(name_ + ": " + kind_ + " format version " + std::to_string(stored_version) +
                       ", this tryon reads version " +
                       (oldest == newest ? std::to_string(newest)
                                         : std::to_string(oldest) + " to " + std::to_string(newest)));
  version_ = stored_version;
  std::uint64_t stored;
  std::memcpy(&stored, data_.data() + data_.size() - kTrailer, kTrailer);
  if (fnv1a64_bytes(data_.data(), data_.size() - kTrailer) != stored)
    throw InvalidInput(name_ + ": checksum mismatch: the " + kind_ + " file is corrupt or truncated");
  pos_ = kHeader;
  end_ = data_.size() - kTrailer;
}

void BinaryFileReader::need(std::size_t n, const char* what) const {
  if (n > end_ - pos_)
    throw InvalidInput(name_ + ": truncated " + kind_ + " file (at byte " + std::to_string(pos_) + ", reading " + what +
                       ")");
}

void BinaryFileReader::get_bytes(void* out, std::size_t n, const char* what) {
  need(n, what);
  if (n > 0) std::memcpy(out, data_.data() + pos_, n);
  pos_ += n;
}

std::string BinaryFileReader::get_string(const char* what) {
  const auto n = get<std::uint32_t>(what);
  need(n, what);
  std::string s(data_.data() + pos_, n);
  pos_ += n;
  return s;
}

void BinaryFileReader::expect_end() const {
  if (pos_ != end_) throw InvalidInput(name_ + ": trailing bytes after the " + kind_ + " data");
}

}  // namespace tryon
