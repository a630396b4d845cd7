#include "rmc/vision/image_files.h"

#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace rmc::vision {

cv::Mat DecodeImage(const std::vector<unsigned char>& bytes, const std::string& name) {
  if (bytes.empty()) throw ImageFileError(name + ": cannot be read as an image (no bytes)");
  if (const std::optional<std::string> problem = EncodedImageProblem(bytes)) {
    throw ImageFileError(name + ": " + *problem);
  }
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& error) {
    throw ImageFileError(name + ": cannot be read as an image (" + error.what() + ")");
  }
  if (image.empty()) throw ImageFileError(name + ": cannot be read as an image");
  return image;
}

cv::Mat ReadImageFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ImageFileError(path + ": cannot be read as an image (cannot open the file)");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw ImageFileError(path + ": cannot be read as an image (read error)");
  return DecodeImage(bytes, path);
}

}  // namespace rmc::vision
