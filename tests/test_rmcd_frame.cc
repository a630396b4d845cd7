// The image of a camera_frame_t as rmcd measures it: raw 8-bit with a stride, raw 16-bit little-endian (its high
// byte), PNG; and what is refused, with the reason.
#include "rmc/rmcd/frame_measurement.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace rmc::lab {
namespace {

using ::testing::HasSubstr;
using Frame = rmc_lcm::camera_frame_t;

// A 3 x 2 image whose pixel (u, v) is 10 v + u + 1.
cv::Mat Expected() {
  cv::Mat image(2, 3, CV_8UC1);
  for (int v = 0; v < 2; ++v)
    for (int u = 0; u < 3; ++u) image.at<uint8_t>(v, u) = static_cast<uint8_t>(10 * v + u + 1);
  return image;
}

Frame Raw(int8_t encoding, int bytes_per_pixel, int stride) {
  Frame f{};
  f.width = 3;
  f.height = 2;
  f.stride = stride;
  f.encoding = encoding;
  f.data.assign(static_cast<size_t>(stride * 2), 0xEE);  // padding beyond each row
  const cv::Mat e = Expected();
  for (int v = 0; v < 2; ++v) {
    for (int u = 0; u < 3; ++u) {
      const uint8_t value = e.at<uint8_t>(v, u);
      const size_t at = static_cast<size_t>(v * stride + u * bytes_per_pixel);
      if (bytes_per_pixel == 1) {
        f.data[at] = value;
      } else {
        f.data[at] = 0x7F;  // low byte, dropped
        f.data[at + 1] = value;
      }
    }
  }
  f.data_size = static_cast<int32_t>(f.data.size());
  return f;
}

void ExpectImage(const std::optional<cv::Mat>& image, const std::string& why) {
  ASSERT_TRUE(image.has_value()) << why;
  ASSERT_EQ(image->type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(*image != Expected()), 0);
}

TEST(RmcdFrame, RawAndPngImages) {
  std::string why;
  ExpectImage(FrameImage(Raw(Frame::ENCODING_MONO8, 1, 5), &why), why);
  ExpectImage(FrameImage(Raw(Frame::ENCODING_MONO16, 2, 7), &why), why);
  Frame png{};
  png.encoding = Frame::ENCODING_PNG;
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(cv::imencode(".png", Expected(), bytes));
  png.data = bytes;
  png.data_size = static_cast<int32_t>(bytes.size());
  ExpectImage(FrameImage(png, &why), why);
  cv::Mat wide;
  Expected().convertTo(wide, CV_16U, 256.0);
  ASSERT_TRUE(cv::imencode(".png", wide, bytes));
  png.data = bytes;
  ExpectImage(FrameImage(png, &why), why);
}

TEST(RmcdFrame, RefusesWhatDoesNotFit) {
  std::string why;
  Frame short_data = Raw(Frame::ENCODING_MONO8, 1, 5);
  short_data.data.resize(9);
  EXPECT_FALSE(FrameImage(short_data, &why).has_value());
  EXPECT_THAT(why, HasSubstr("a 3 x 2 frame of stride 5 does not fit its 9 bytes"));
  Frame narrow = Raw(Frame::ENCODING_MONO16, 2, 7);
  narrow.stride = 5;  // fewer than 3 x 2 bytes per row
  EXPECT_FALSE(FrameImage(narrow, &why).has_value());
  Frame huge = Raw(Frame::ENCODING_MONO16, 2, 7);
  huge.width = 2'000'000'000;  // width x 2 bytes does not fit an int
  huge.stride = 2'000'000'000;
  EXPECT_FALSE(FrameImage(huge, &why).has_value());
  Frame unknown = Raw(Frame::ENCODING_MONO8, 1, 3);
  unknown.encoding = 9;
  EXPECT_FALSE(FrameImage(unknown, &why).has_value());
  EXPECT_THAT(why, HasSubstr("unknown encoding 9"));
  Frame garbage{};
  garbage.encoding = Frame::ENCODING_PNG;
  garbage.data = {1, 2, 3};
  EXPECT_FALSE(FrameImage(garbage, &why).has_value());
  EXPECT_THAT(why, HasSubstr("does not decode"));
  // A PNG cut short (a datagram lost in the middle of a frame) is refused, not measured half decoded.
  std::vector<unsigned char> png;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(64, 64, CV_8UC1, cv::Scalar(128)), png));
  Frame whole{};
  whole.encoding = Frame::ENCODING_PNG;
  whole.data.assign(png.begin(), png.end());
  EXPECT_TRUE(FrameImage(whole, &why).has_value()) << why;
  Frame cut = whole;
  cut.data.resize(png.size() / 2);
  EXPECT_FALSE(FrameImage(cut, &why).has_value());
  EXPECT_THAT(why, HasSubstr("truncated PNG"));
}

}  // namespace
}  // namespace rmc::lab
