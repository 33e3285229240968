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

std::vector<uint8_t> EncodePng(const core::Image& image) {
  cv::Mat bgr;
  cv::cvtColor(Wrap(image), bgr, cv::COLOR_RGB2BGR);
  std::vector<uint8_t> out;
  cv::imencode(".png", bgr, out);
  return out;
}

std::vector<uint8_t> EncodePng(const core::LabelImage& labels) {
  const cv::Mat gray(labels.height, labels.width, CV_8UC1, const_cast<uint8_t*>(labels.labels.data()));
  std::vector<uint8_t> out;
  cv::imencode(".png", gray, out);
  return out;
}

core::Image DecodePng(const std::vector<uint8_t>& bytes, const std::string& where) {
  const cv::Mat bgr = bytes.empty() ? cv::Mat() : cv::imdecode(bytes, cv::IMREAD_COLOR);
  core::Require(!bgr.empty(), where, "not a readable PNG image");
  core::Image out(bgr.cols, bgr.rows);
  cv::Mat dst = Wrap(out);
  cv::cvtColor(bgr, dst, cv::COLOR_BGR2RGB);
  return out;
}

core::LabelImage DecodeLabelPng(const std::vector<uint8_t>& bytes, double resolution_m, const std::string& where) {
  const cv::Mat gray = bytes.empty() ? cv::Mat() : cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  core::Require(!gray.empty() && gray.type() == CV_8UC1, where, "not a readable 8-bit label PNG");
  core::LabelImage out;
  out.width = gray.cols;
  out.height = gray.rows;
  out.resolution_m = resolution_m;
  out.labels.assign(gray.data, gray.data + gray.total());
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
