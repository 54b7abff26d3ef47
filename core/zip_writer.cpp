#include "core/zip_writer.h"

#include "core/errors.h"

#include <zlib.h>

#include <limits>

namespace parting {

namespace {

constexpr uint16_t kDosDate = (0 << 9) | (1 << 5) | 1;  // 1980-01-01
constexpr uint16_t kDosTime = 0;
constexpr uint16_t kDeflate = 8;
constexpr uint16_t kVersion = 20;  // 2.0: deflate

void put16(std::string& s, uint16_t v) {
  s += static_cast<char>(v & 0xff);
  s += static_cast<char>(v >> 8);
}

void put32(std::string& s, uint32_t v) {
  put16(s, static_cast<uint16_t>(v & 0xffff));
  put16(s, static_cast<uint16_t>(v >> 16));
}

/// Raw deflate (no zlib header), as ZIP's method 8 stores it.
std::string deflateRaw(const std::string& data, const std::string& path) {
  z_stream z{};
  // Fastest level: on igea's 23 MB of model XML 0.2 s for 5.3 MB, against
  // 0.8 s for 4.3 MB at the default level.
  if (deflateInit2(&z, Z_BEST_SPEED, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw InputError(path, "zlib cannot start compressing");
  std::string out(deflateBound(&z, static_cast<uLong>(data.size())), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int status = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  if (status != Z_STREAM_END) throw InputError(path, "zlib could not compress an entry");
  return out;
}

}  // namespace

ZipWriter::ZipWriter(const std::string& path) : path_(path), out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_) throw InputError(path, "cannot create the file");
}

void ZipWriter::write(const std::string& bytes) {
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out_) throw InputError(path_, "write error (disk full?)");
  written_ += bytes.size();
}

/// The run of fields the local header and the central directory entry both
/// hold, from "version needed" to "extra field length".
void ZipWriter::putSharedFields(std::string& s, const Entry& e) {
  put16(s, kVersion);  // needed to extract
  put16(s, 0);         // flags
  put16(s, kDeflate);
  put16(s, kDosTime);
  put16(s, kDosDate);
  put32(s, e.crc);
  put32(s, e.compressedSize);
  put32(s, e.size);
  put16(s, static_cast<uint16_t>(e.name.size()));
  put16(s, 0);  // extra field length
}

void ZipWriter::add(const std::string& name, const std::string& data) {
  constexpr uint64_t kMax = std::numeric_limits<uint32_t>::max();
  if (data.size() >= kMax || written_ >= kMax) throw InputError(path_, "larger than 4 GiB (ZIP64 is not written)");
  const std::string packed = deflateRaw(data, path_);
  Entry e;
  e.name = name;
  e.crc = static_cast<uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(data.size())));
  e.compressedSize = static_cast<uint32_t>(packed.size());
  e.size = static_cast<uint32_t>(data.size());
  e.offset = static_cast<uint32_t>(written_);
  std::string header;
  put32(header, 0x04034b50);  // local file header
  putSharedFields(header, e);
  header += name;
  write(header);
  write(packed);
  entries_.push_back(e);
}

void ZipWriter::finish() {
  const uint64_t directoryStart = written_;
  std::string directory;
  for (const Entry& e : entries_) {
    put32(directory, 0x02014b50);  // central directory header
    put16(directory, kVersion);    // made by
    putSharedFields(directory, e);
    put16(directory, 0);  // comment
    put16(directory, 0);  // disk
    put16(directory, 0);  // internal attributes
    put32(directory, 0);  // external attributes
    put32(directory, e.offset);
    directory += e.name;
  }
  if (directoryStart + directory.size() >= std::numeric_limits<uint32_t>::max())
    throw InputError(path_, "larger than 4 GiB (ZIP64 is not written)");
  std::string end;
  put32(end, 0x06054b50);  // end of central directory
  put16(end, 0);
  put16(end, 0);
  put16(end, static_cast<uint16_t>(entries_.size()));
  put16(end, static_cast<uint16_t>(entries_.size()));
  put32(end, static_cast<uint32_t>(directory.size()));
  put32(end, static_cast<uint32_t>(directoryStart));
  put16(end, 0);  // comment length
  write(directory);
  write(end);
  out_.close();
  if (!out_) throw InputError(path_, "write error on closing");
}

}  // namespace parting
