// The structure of encoded PNG and JPEG images (image_files.h: EncodedImageProblem). Only the structure: the pixels
// are OpenCV's to decode. A PNG is a signature and chunks (length, type, data, CRC-32 of type and data) ending with
// IEND, so truncation and any corruption of a chunk show. A JPEG is markers (0xFF and a code), most with a length,
// and after each start of scan the compressed data, where a 0xFF byte is always followed by 0x00 (a stuffed byte)
// or a restart marker; the file ends with the end marker 0xFFD9. A truncated JPEG lacks that end marker; corruption
// inside the compressed data shows only when it breaks that structure (JPEG has no checksum).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rmc/vision/image_files.h"

namespace rmc::vision {
namespace {

using Bytes = std::vector<unsigned char>;

std::string Hex(unsigned value) {
  static const char digits[] = "0123456789ABCDEF";
  return std::string("0x") + digits[(value >> 4) & 0xF] + digits[value & 0xF];
}

// ---- PNG --------------------------------------------------------------------------------------------------------

constexpr std::array<unsigned char, 8> kPngSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};

bool StartsWithPngSignature(const Bytes& bytes) {
  if (bytes.size() < kPngSignature.size()) return false;
  for (std::size_t i = 0; i < kPngSignature.size(); ++i) {
    if (bytes[i] != kPngSignature[i]) return false;
  }
  return true;
}

uint32_t BigEndian32(const Bytes& bytes, std::size_t at) {
  return (uint32_t{bytes[at]} << 24) | (uint32_t{bytes[at + 1]} << 16) | (uint32_t{bytes[at + 2]} << 8) |
         uint32_t{bytes[at + 3]};
}

// CRC-32 as the PNG specification defines it (ISO 3309: polynomial 0xEDB88320 reflected, initial and final
// complement), one byte at a time from a table of the 256 byte values.
uint32_t Crc32(const Bytes& bytes, std::size_t begin, std::size_t end) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = begin; i < end; ++i) c = table[(c ^ bytes[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::optional<std::string> PngProblem(const Bytes& bytes) {
  std::size_t at = kPngSignature.size();
  bool first = true;
  bool image_data = false;
  while (true) {
    if (bytes.size() - at < 12) {
      return "truncated PNG: the file ends at byte " + std::to_string(bytes.size()) + " before its IEND chunk";
    }
    const uint32_t length = BigEndian32(bytes, at);
    const std::string type(bytes.begin() + static_cast<std::ptrdiff_t>(at + 4),
                           bytes.begin() + static_cast<std::ptrdiff_t>(at + 8));
    for (char c : type) {
      if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'))) {
        return "corrupt PNG: no chunk type at byte " + std::to_string(at + 4);
      }
    }
    if (length > 0x7FFFFFFFu) {  // the specification's limit
      return "corrupt PNG: chunk " + type + " at byte " + std::to_string(at) + " claims " + std::to_string(length) +
             " bytes";
    }
    if (bytes.size() - at - 12 < length) {
      return "truncated PNG: chunk " + type + " at byte " + std::to_string(at) + " holds " + std::to_string(length) +
             " bytes, the file has " + std::to_string(bytes.size() - at - 12) + " more";
    }
    if (first && type != "IHDR") return "corrupt PNG: the first chunk is " + type + ", not IHDR";
    first = false;
    const std::size_t data_end = at + 8 + length;
    if (Crc32(bytes, at + 4, data_end) != BigEndian32(bytes, data_end)) {
      return "corrupt PNG: chunk " + type + " at byte " + std::to_string(at) + " fails its CRC check";
    }
    image_data = image_data || type == "IDAT";
    at = data_end + 4;
    if (type == "IEND") break;
  }
  if (!image_data) return "corrupt PNG: no image data (IDAT chunk)";
  if (at != bytes.size()) {
    return "corrupt PNG: " + std::to_string(bytes.size() - at) + " bytes after the IEND chunk";
  }
  return std::nullopt;
}

// ---- JPEG -------------------------------------------------------------------------------------------------------

bool StartsLikeJpeg(const Bytes& bytes) { return bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8; }

bool IsRestart(unsigned code) { return code >= 0xD0 && code <= 0xD7; }

// Start of frame, of any of the coding processes: 0xC0..0xCF but DHT (0xC4), JPG (0xC8) and DAC (0xCC).
bool IsStartOfFrame(unsigned code) {
  return code >= 0xC0 && code <= 0xCF && code != 0xC4 && code != 0xC8 && code != 0xCC;
}

// Markers with a length field: 0xC0..0xFE but the restarts, SOI and EOI. (0x01, TEM, stands alone; 0x02..0xBF are
// reserved.)
bool HasLength(unsigned code) {
  return code >= 0xC0 && code <= 0xFE && !IsRestart(code) && code != 0xD8 && code != 0xD9;
}

constexpr const char* kNoEnd = "truncated JPEG: the file ends before its end marker (0xFFD9)";

std::optional<std::string> JpegProblem(const Bytes& bytes) {
  std::size_t at = 2;  // after SOI
  bool frame = false;
  bool scan = false;
  while (true) {
    if (at >= bytes.size()) return std::string(kNoEnd);
    if (bytes[at] != 0xFF) return "corrupt JPEG: no marker at byte " + std::to_string(at);
    while (at < bytes.size() && bytes[at] == 0xFF) ++at;  // fill bytes
    if (at >= bytes.size()) return std::string(kNoEnd);
    const unsigned code = bytes[at];
    const std::size_t marker = at - 1;
    ++at;
    if (code == 0xD9) break;  // EOI
    if (code == 0x01 || IsRestart(code)) continue;
    if (!HasLength(code)) {
      return "corrupt JPEG: marker " + Hex(code) + " at byte " + std::to_string(marker) + " cannot be there";
    }
    if (bytes.size() - at < 2) return std::string(kNoEnd);
    const std::size_t length = (std::size_t{bytes[at]} << 8) | bytes[at + 1];
    if (length < 2) {
      return "corrupt JPEG: marker " + Hex(code) + " at byte " + std::to_string(marker) + " has length " +
             std::to_string(length);
    }
    if (bytes.size() - at < length) return std::string(kNoEnd);
    at += length;
    frame = frame || IsStartOfFrame(code);
    if (code != 0xDA) continue;
    // Start of scan: the compressed data runs to the next marker that is neither a stuffed 0x00 nor a restart.
    if (!frame) return "corrupt JPEG: a scan before any frame header";
    scan = true;
    while (true) {
      if (at >= bytes.size()) return std::string(kNoEnd);
      if (bytes[at] != 0xFF) {
        ++at;
        continue;
      }
      if (at + 1 >= bytes.size()) return std::string(kNoEnd);
      const unsigned next = bytes[at + 1];
      if (next == 0x00 || IsRestart(next)) {
        at += 2;
      } else if (next == 0xFF) {
        ++at;  // a fill byte before a marker
      } else {
        break;  // a marker: back to the markers' loop
      }
    }
  }
  if (!frame || !scan) return "corrupt JPEG: no image data (frame header and scan)";
  if (at != bytes.size()) {
    return "corrupt JPEG: " + std::to_string(bytes.size() - at) + " bytes after the end marker (0xFFD9)";
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> EncodedImageProblem(const std::vector<unsigned char>& bytes) {
  if (StartsWithPngSignature(bytes)) return PngProblem(bytes);
  if (StartsLikeJpeg(bytes)) return JpegProblem(bytes);
  return std::nullopt;
}

}  // namespace rmc::vision
