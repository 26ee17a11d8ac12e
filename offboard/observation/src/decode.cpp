// OpenCV stays in this file: the history's header does not include it.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aeroact/observation/history.hpp"

namespace aeroact::observation {

std::string decode_jpeg(const std::vector<uint8_t>& data, Frame& frame) {
  if (data.size() < 4 || data[0] != 0xFF || data[1] != 0xD8) return "data is not a JPEG (no SOI marker)";
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(cv::Mat(1, static_cast<int>(data.size()), CV_8UC1, const_cast<uint8_t*>(data.data())),
                       cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    return std::string("JPEG does not decode: ") + e.what();
  }
  if (bgr.empty() || bgr.type() != CV_8UC3) return "JPEG does not decode (" + std::to_string(data.size()) + " bytes)";
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  frame.width = rgb.cols;
  frame.height = rgb.rows;
  frame.rgb.assign(rgb.data, rgb.data + rgb.total() * rgb.elemSize());
  return "";
}

}  // namespace aeroact::observation
