#include "sim/render/image_io.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace gtrs::render {

namespace {

cv::Mat Wrap(const core::Image& im) {
  return cv::Mat(im.height, im.width, CV_8UC3, const_cast<uint8_t*>(im.rgb.data()));
}

}  // namespace

void WritePng(const core::Image& image, const std::string& path) {
  core::Require(!image.empty(), path, "nothing to write: the image is empty");
  cv::Mat bgr;
  cv::cvtColor(Wrap(image), bgr, cv::COLOR_RGB2BGR);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr);
  } catch (const cv::Exception& e) {
    throw core::InputError(path, std::string("cannot write the PNG: ") + e.what());
  }
  core::Require(ok, path, "cannot write the PNG (is the folder there and writable?)");
}

core::Image ReadPng(const std::string& path) {
  const cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  core::Require(!bgr.empty(), path, "cannot read an image from this file");
  core::Image out(bgr.cols, bgr.rows);
  cv::Mat dst = Wrap(out);
  cv::cvtColor(bgr, dst, cv::COLOR_BGR2RGB);
  return out;
}

core::Image ViewSheet(const core::Image& front, const core::Image& back, const core::Image& bev) {
  constexpr int kMargin = 4;
  const int views_h = front.height + (back.empty() ? 0 : kMargin + back.height);
  const int views_w = std::max(front.width, back.width);
  const int bev_side = bev.empty() ? 0 : views_h;
  core::Image out(kMargin + views_w + (bev_side ? kMargin + bev_side : 0) + kMargin, kMargin + views_h + kMargin);
  cv::Mat sheet = Wrap(out);
  sheet.setTo(cv::Scalar(20, 20, 22));
  Wrap(front).copyTo(sheet(cv::Rect(kMargin, kMargin, front.width, front.height)));
  if (!back.empty()) Wrap(back).copyTo(sheet(cv::Rect(kMargin, 2 * kMargin + front.height, back.width, back.height)));
  if (bev_side) {
    cv::Mat scaled;
    cv::resize(Wrap(bev), scaled, cv::Size(bev_side, bev_side), 0, 0, cv::INTER_NEAREST);
    scaled.copyTo(sheet(cv::Rect(2 * kMargin + views_w, kMargin, bev_side, bev_side)));
  }
  return out;
}

}  // namespace gtrs::render
