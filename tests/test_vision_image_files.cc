// Reading camera images (vision/include/rmc/vision/image_files.h): a rendered frame encoded as PNG and as JPEG
// decodes to the pixels written, and the same files cut anywhere, with a byte changed, or with bytes appended are
// refused with the file named, never half decoded (OpenCV alone fills a truncated JPEG with grey, with a warning).
#include "rmc/vision/image_files.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "rmc/vision/camera_file.h"
#include "rmc/vision/ruler_camera.h"
#include "rmc/vision/vision_files.h"
#include "test_files.h"
#include "vision_fixtures.h"

namespace rmc::vision {
namespace {

using Bytes = std::vector<unsigned char>;

// A frame of the lab's ruler as the camera would see it, on a small crop of its sensor (fast to encode).
const cv::Mat& RulerImage() {
  static const cv::Mat image = [] {
    const RulerCamera camera(LoadRulerFile(testing::kLabRuler), testing::LabLikeCamera(320, 256));
    return camera.Render(PerpendicularPose(0.1183, 0.0012, 0.05, 0.03), testing::Realistic(), 5).image;
  }();
  return image;
}

Bytes Encoded(const std::string& extension) {
  Bytes bytes;
  EXPECT_TRUE(cv::imencode(extension, RulerImage(), bytes));
  return bytes;
}

// The message DecodeImage throws, or "" when it decodes.
std::string DecodeProblem(const Bytes& bytes, const std::string& name) {
  try {
    DecodeImage(bytes, name);
  } catch (const ImageFileError& e) {
    return e.what();
  }
  return "";
}

Bytes Cut(const Bytes& bytes, std::size_t size) {
  return Bytes(bytes.begin(), bytes.begin() + static_cast<long>(size));
}

TEST(ImageFiles, DecodesWholePngAndJpegFiles) {
  for (const std::string extension : {".png", ".jpg"}) {
    const Bytes bytes = Encoded(extension);
    EXPECT_EQ(EncodedImageProblem(bytes), std::nullopt) << extension;
    const cv::Mat image = DecodeImage(bytes, "frame" + extension);
    ASSERT_EQ(image.type(), CV_8UC1) << extension;
    ASSERT_EQ(image.size(), RulerImage().size()) << extension;
    // PNG is lossless; JPEG at OpenCV's default quality (95) stays within a few grey levels on average.
    const double mean_error = cv::norm(image, RulerImage(), cv::NORM_L1) / static_cast<double>(image.total());
    EXPECT_LE(mean_error, extension == ".png" ? 0.0 : 2.0) << extension;
  }
}

// Progressive JPEG (several scans, tables between them) and restart markers inside the compressed data are whole
// files too.
TEST(ImageFiles, DecodesProgressiveJpegWithRestartMarkers) {
  Bytes bytes;
  ASSERT_TRUE(cv::imencode(".jpg", RulerImage(), bytes,
                           {cv::IMWRITE_JPEG_PROGRESSIVE, 1, cv::IMWRITE_JPEG_RST_INTERVAL, 4}));
  EXPECT_EQ(EncodedImageProblem(bytes), std::nullopt);
  EXPECT_EQ(DecodeImage(bytes, "progressive.jpg").size(), RulerImage().size());
  EXPECT_NE(EncodedImageProblem(Cut(bytes, bytes.size() * 3 / 4)), std::nullopt);
}

// Cut in half, and at many other places: always refused, as truncated, with the name. (OpenCV decodes the JPEG
// halves: the test of the check is that the decoder alone would have accepted them.)
TEST(ImageFiles, RefusesTruncatedFiles) {
  for (const std::string extension : {".png", ".jpg"}) {
    const Bytes bytes = Encoded(extension);
    const Bytes half = Cut(bytes, bytes.size() / 2);
    const std::string problem = DecodeProblem(half, "half" + extension);
    EXPECT_EQ(problem.rfind("half" + extension + ": truncated", 0), 0u) << problem;
    if (extension == ".jpg") {
      EXPECT_FALSE(cv::imdecode(half, cv::IMREAD_UNCHANGED).empty()) << "OpenCV alone would measure it";
    }
    // (Cut within the first bytes, the format is not recognised and OpenCV refuses it.)
    for (std::size_t size = 1; size < bytes.size(); size += bytes.size() / 37 + 1) {
      EXPECT_NE(DecodeProblem(Cut(bytes, size), "cut" + extension), "") << extension << " cut at " << size;
    }
    // One byte short: the last byte of the PNG's IEND CRC, the JPEG's end marker.
    EXPECT_NE(EncodedImageProblem(Cut(bytes, bytes.size() - 1)), std::nullopt) << extension;
  }
}

// A changed byte in a PNG fails its chunk's CRC; bytes after the end of either format are not an image of it.
TEST(ImageFiles, RefusesCorruptFiles) {
  Bytes png = Encoded(".png");
  const std::string text(png.begin(), png.end());
  const std::size_t image_data = text.find("IDAT");
  ASSERT_NE(image_data, std::string::npos);
  png[image_data + 4 + 100] ^= 0x10;  // a byte of the compressed pixels
  EXPECT_NE(DecodeProblem(png, "flipped.png").find("fails its CRC check"), std::string::npos);
  for (const std::string extension : {".png", ".jpg"}) {
    Bytes appended = Encoded(extension);
    appended.insert(appended.end(), {'t', 'a', 'i', 'l'});
    EXPECT_NE(DecodeProblem(appended, "appended" + extension).find("4 bytes after the"), std::string::npos)
        << extension;
  }
  // A JPEG whose compressed data holds a marker that cannot stand there (0xFF 0x02 is reserved).
  Bytes jpeg = Encoded(".jpg");
  const std::size_t middle = jpeg.size() / 2;
  jpeg[middle] = 0xFF;
  jpeg[middle + 1] = 0x02;
  EXPECT_NE(DecodeProblem(jpeg, "marker.jpg").find("cannot be there"), std::string::npos);
  // Not an image at all.
  EXPECT_NE(DecodeProblem({'n', 'o', 't'}, "text.png").find("text.png: cannot be read as an image"),
            std::string::npos);
  EXPECT_NE(DecodeProblem({}, "empty.png").find("empty.png: cannot be read as an image"), std::string::npos);
}

class ImageFilesOnDisk : public testing::FolderTest {
 protected:
  ImageFilesOnDisk() : FolderTest("rmc_test_vision_image_files_") {}
};

TEST_F(ImageFilesOnDisk, NamesTheFileItRefuses) {
  const Bytes bytes = Encoded(".jpg");
  const Bytes half = Cut(bytes, bytes.size() / 2);
  const std::string path = Write("cut.jpg", std::string(half.begin(), half.end()));
  try {
    ReadImageFile(path);
    ADD_FAILURE() << "a truncated file was read";
  } catch (const ImageFileError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": truncated JPEG", 0), 0u) << e.what();
  }
  EXPECT_THROW(ReadImageFile(Path("missing.png")), ImageFileError);
  const std::string whole = Write("whole.jpg", std::string(bytes.begin(), bytes.end()));
  EXPECT_EQ(ReadImageFile(whole).size(), RulerImage().size());
}

}  // namespace
}  // namespace rmc::vision
