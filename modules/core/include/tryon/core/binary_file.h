#pragma once
// The layout our binary files share (bindings, skin weights, shape models): an 8-byte
// magic, a uint32 format version, the payload in native little-endian
// order, and an FNV-1a 64 checksum of every byte before it. The writer
// collects the bytes; the reader checks magic, version and checksum first,
// then reads the payload, naming the file and the field whenever it ends
// too soon.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>

namespace tryon {

class BinaryFileWriter {
 public:
  /// @pre magic has 8 characters
  BinaryFileWriter(const char (&magic)[8], std::uint32_t version);
  template <class T>
  void put(const T& value) {
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void put_bytes(const void* data, std::size_t n) { bytes_.append(static_cast<const char*>(data), n); }
  /// A uint32 length, then the characters.
  void put_string(const std::string& s);
  /// Appends the checksum and writes the file atomically (write_file_atomically).
  void write(const std::filesystem::path& path);

 private:
  std::string bytes_;
};

class BinaryFileReader {
 public:
  /// Reads `path` and checks it: InvalidInput naming the file and `kind`
  /// (e.g. "binding") for another magic, another version, a file too short
  /// or a checksum mismatch.
  BinaryFileReader(const std::filesystem::path& path, const char (&magic)[8], std::uint32_t version,
                   const std::string& kind);
  /// The same checks on bytes already in memory (`name` in messages).
  BinaryFileReader(std::string bytes, std::string name, const char (&magic)[8], std::uint32_t version,
                   const std::string& kind);
  /// For a format whose older versions are still read: any version in
  /// [oldest, newest] is accepted, and version() says which the file has.
  BinaryFileReader(std::string bytes, std::string name, const char (&magic)[8], std::uint32_t oldest,
                   std::uint32_t newest, const std::string& kind);
  /// The file's format version.
  std::uint32_t version() const { return version_; }
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  void get_bytes(void* out, std::size_t n, const char* what);
  /// What put_string wrote.
  std::string get_string(const char* what);
  /// Payload bytes not read yet.
  std::size_t remaining() const { return end_ - pos_; }
  /// The file's name, for messages.
  const std::string& name() const { return name_; }
  /// InvalidInput unless the whole payload was read.
  void expect_end() const;

 private:
  void need(std::size_t n, const char* what) const;
  std::string data_;
  std::string name_, kind_;
  std::size_t pos_ = 0, end_ = 0;
  std::uint32_t version_ = 0;
};

}  // namespace tryon
