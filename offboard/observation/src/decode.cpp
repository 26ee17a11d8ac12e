// OpenCV stays in this file: the history's header does not include it.
#include <opencv2/imgcodecs.hpp>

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
  // BGR -> RGB while copying into the frame, in one pass: cv::cvtColor costs ~0.5 ms here right
  // after a decode (its parallel dispatch), the loop ~0.05 ms.
  frame.width = bgr.cols;
  frame.height = bgr.rows;
  frame.rgb.resize(static_cast<size_t>(bgr.cols) * bgr.rows * 3);
  uint8_t* out = frame.rgb.data();
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* in = bgr.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, in += 3, out += 3) out[0] = in[2], out[1] = in[1], out[2] = in[0];
  }
  return "";
}

}  // namespace aeroact::observation
