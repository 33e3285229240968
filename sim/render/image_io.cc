#include "sim/render/image_io.h"

#include <opencv2/imgproc.hpp>

namespace gtrs::render {

namespace {

cv::Mat Wrap(const core::Image& im) {
  return cv::Mat(im.height, im.width, CV_8UC3, const_cast<uint8_t*>(im.rgb.data()));
}

}  // namespace

core::Image ViewSheet(const core::Image& front, const core::Image& back, const core::Image& bev) {
  constexpr int kMargin = 4;
  const int views_h = front.height + (back.empty() ? 0 : kMargin + back.height);
  const int views_w = std::max(front.width, back.width);
  const int bev_side = bev.empty() ? 0 : views_h;
  core::Image out(kMargin + views_w + (bev_side ? kMargin + bev_side : 0) + kMargin,
                  kMargin + views_h + kMargin);
  cv::Mat sheet = Wrap(out);
  sheet.setTo(cv::Scalar(20, 20, 22));
  Wrap(front).copyTo(sheet(cv::Rect(kMargin, kMargin, front.width, front.height)));
  if (!back.empty())
    Wrap(back).copyTo(
        sheet(cv::Rect(kMargin, 2 * kMargin + front.height, back.width, back.height)));
  if (bev_side) {
    cv::Mat scaled;
    cv::resize(Wrap(bev), scaled, cv::Size(bev_side, bev_side), 0, 0, cv::INTER_NEAREST);
    scaled.copyTo(sheet(cv::Rect(2 * kMargin + views_w, kMargin, bev_side, bev_side)));
  }
  return out;
}

}  // namespace gtrs::render
