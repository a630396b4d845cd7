// Reading camera images from files and from encoded bytes (a PNG frame of an LCM message), refusing the ones a
// decoder would only half decode. OpenCV's JPEG decoder fills a truncated file's missing rows with grey and only
// warns on stderr ("Premature end of JPEG file"); such a frame must never be measured. So the file's structure is
// checked before it is decoded: a PNG's chunks with their CRCs up to IEND, a JPEG's markers and compressed data up
// to its end marker (docs/vision.md, "Image files").
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace rmc::vision {

// An image file that cannot be used: "NAME: problem".
class ImageFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The first structural problem of an encoded PNG or JPEG image (told by its first bytes, not by a file name):
// truncated, a chunk's CRC wrong, a marker that cannot be there, bytes after the end. nullopt when its structure is
// whole, or when the bytes are of another format (which is then left to OpenCV's decoder alone).
std::optional<std::string> EncodedImageProblem(const std::vector<unsigned char>& bytes);

// The image the bytes encode, as OpenCV decodes it unchanged (depth and channels as stored). Throws ImageFileError
// "NAME: problem" when EncodedImageProblem finds one or OpenCV cannot decode the bytes; `name` says where they came
// from (a path, "frame 12").
cv::Mat DecodeImage(const std::vector<unsigned char>& bytes, const std::string& name);

// DecodeImage of the file's bytes; ImageFileError "PATH: problem" also when the file cannot be read.
cv::Mat ReadImageFile(const std::string& path);

}  // namespace rmc::vision
