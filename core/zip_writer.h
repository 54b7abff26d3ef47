// A minimal ZIP archive writer (PKWARE APPNOTE 6.3: local headers, deflated
// entries through zlib, central directory), enough for the OPC packages that
// 3MF files are. No ZIP64: an entry or the archive past 4 GiB is refused.
// Entries carry a fixed date (1980-01-01), so the same content gives the
// same bytes.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace parting {

class ZipWriter {
 public:
  /// Creates (truncates) `path`. Throws InputError naming it when it cannot be opened.
  explicit ZipWriter(const std::string& path);
  ZipWriter(const ZipWriter&) = delete;
  ZipWriter& operator=(const ZipWriter&) = delete;

  /// Adds one deflated entry. Throws InputError on a write error or past 4 GiB.
  void add(const std::string& name, const std::string& data);
  /// Writes the central directory and closes the file; an archive not finished is incomplete.
  void finish();

 private:
  struct Entry {
    std::string name;
    uint32_t crc = 0, compressedSize = 0, size = 0, offset = 0;
  };
  void write(const std::string& bytes);
  static void putSharedFields(std::string& s, const Entry& e);

  std::string path_;
  std::ofstream out_;
  uint64_t written_ = 0;
  std::vector<Entry> entries_;
};

}  // namespace parting
