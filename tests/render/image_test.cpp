// Images: PNG round trip, decoding errors, comparison, difference images, labels, sheets.
#include <gtest/gtest.h>

#include <filesystem>

#include "hanim/render/image.hpp"
#include "render_test_util.hpp"

namespace hanim::render {
namespace {

Image gradient(int w, int h) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = img.pixel(x, y);
      p[0] = static_cast<std::uint8_t>(x * 255 / std::max(1, w - 1));
      p[1] = static_cast<std::uint8_t>(y * 255 / std::max(1, h - 1));
      p[2] = 77;
      p[3] = static_cast<std::uint8_t>(x % 2 ? 255 : 128);
    }
  return img;
}

TEST(Image, PngRoundTripIsExact) {
  const Image a = gradient(37, 21);
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(encode_png(a, png).ok());
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  Image b;
  int components = 0;
  ASSERT_TRUE(decode_image(png, b, &components).ok());
  EXPECT_EQ(components, 4);
  EXPECT_EQ(b.width, 37);
  EXPECT_EQ(b.height, 21);
  EXPECT_EQ(a.rgba, b.rgba);
}

TEST(Image, WriteAndReadAFile) {
  const auto path = test::output_dir() / "image_test_roundtrip.png";
  const Image a = gradient(5, 3);
  ASSERT_TRUE(write_png(a, path.string()).ok());
  Image b;
  ASSERT_TRUE(read_image_file(path.string(), b).ok());
  EXPECT_EQ(a.rgba, b.rgba);
  EXPECT_EQ(write_png(a, "/nonexistent-dir/x.png").code, ErrorCode::FileWrite);
  EXPECT_EQ(read_image_file("/nonexistent-dir/x.png", b).code, ErrorCode::FileRead);
  std::vector<std::uint8_t> bytes;
  EXPECT_EQ(encode_png(Image(), bytes).code, ErrorCode::ImageEncode);
}

TEST(Image, GarbageDoesNotDecode) {
  const std::vector<std::uint8_t> junk = {'n', 'o', 't', ' ', 'a', 'n',
                                          ' ', 'i', 'm', 'a', 'g', 'e'};
  Image out;
  const Status s = decode_image(junk, out);
  EXPECT_EQ(s.code, ErrorCode::ImageDecode);
  EXPECT_FALSE(s.message.empty());
  EXPECT_TRUE(out.empty());
}

TEST(Image, CompareAndDifference) {
  Image a = gradient(10, 10), b = a;
  ImageDifference d = compare_images(a, b, 10);
  EXPECT_TRUE(d.same_size);
  EXPECT_EQ(d.mean_abs, 0);
  EXPECT_EQ(d.pixels_over, 0u);
  b.pixel(3, 4)[1] = static_cast<std::uint8_t>(a.pixel(3, 4)[1] ^ 0x80);  // off by 128
  b.pixel(5, 5)[0] = static_cast<std::uint8_t>(a.pixel(5, 5)[0] + 5);
  d = compare_images(a, b, 10);
  EXPECT_EQ(d.pixels_over, 1u);
  EXPECT_EQ(d.max_abs, 128);
  EXPECT_DOUBLE_EQ(d.fraction_over, 0.01);
  EXPECT_NEAR(d.mean_abs, (128.0 + std::abs(int(b.pixel(5, 5)[0]) - int(a.pixel(5, 5)[0]))) / 300,
              1e-9);
  const Image diff = difference_image(a, b, 10);
  EXPECT_EQ(diff.pixel(3, 4)[0], 255);  // over the threshold: marked red
  EXPECT_EQ(diff.pixel(0, 0)[0], 0);
  EXPECT_FALSE(compare_images(a, Image(3, 3), 10).same_size);
  EXPECT_TRUE(difference_image(a, Image(3, 3), 10).empty());
}

TEST(Image, LabelsAndContactSheet) {
  Image img(40, 12);
  const std::uint8_t white[4] = {255, 255, 255, 255};
  draw_label(img, 1, 1, "12 T=0.4", white, 1);
  int lit = 0;
  for (std::size_t i = 0; i < img.rgba.size(); i += 4) lit += img.rgba[i] == 255;
  EXPECT_GT(lit, 20);
  draw_label(img, 38, 10, "CLIPPED", white, 3);  // must not write outside the image

  std::vector<Image> frames(5, gradient(100, 50));
  std::vector<std::string> labels = {"0", "1", "2"};
  Image sheet;
  ASSERT_TRUE(make_contact_sheet(frames, labels, 0, 0, sheet).ok());
  EXPECT_EQ(sheet.width, (100 + 2) * 3 + 2);  // 3 columns for 5 frames, 2 rows
  EXPECT_EQ(sheet.height, (50 + 2) * 2 + 2);
  ASSERT_TRUE(make_contact_sheet(frames, labels, 5, 260, sheet).ok());
  EXPECT_LE(sheet.width, 260);  // shrunk to fit
  frames.push_back(gradient(10, 10));
  EXPECT_EQ(make_contact_sheet(frames, labels, 0, 0, sheet).code, ErrorCode::SizeMismatch);
}

TEST(Image, Downscale) {
  Image img(4, 2);
  for (int x = 0; x < 4; ++x) img.pixel(x, 0)[0] = img.pixel(x, 1)[0] = x < 2 ? 0 : 200;
  const Image half = downscale(img, 2);
  EXPECT_EQ(half.width, 2);
  EXPECT_EQ(half.height, 1);
  EXPECT_EQ(half.pixel(0, 0)[0], 0);
  EXPECT_EQ(half.pixel(1, 0)[0], 200);
}

}  // namespace
}  // namespace hanim::render
