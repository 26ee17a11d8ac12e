// OpenCV stays in this file: the history's header does not include it.
#include <opencv2/imgcodecs.hpp>

#include "aeroact/observation/history.hpp"

namespace aeroact::observation {

std::string decode_jpeg(const std::vector<uint8_t>& data, Frame& frame) {
  if (data.size() < 4 || data[0] != 0xFF || data[1] != 0xD8) return "data is not a JPEG (no SOI marker)";
  // Into the frame's own buffer when it is of the JPEG's size (imdecode keeps a destination of
  // the right size and type), else into a new one.
  const bool in_place =
      frame.width > 0 && frame.height > 0 && frame.rgb.size() == static_cast<size_t>(frame.width) * frame.height * 3;
  cv::Mat bgr;
  if (in_place) bgr = cv::Mat(frame.height, frame.width, CV_8UC3, frame.rgb.data());
  try {
    const cv::Mat encoded(1, static_cast<int>(data.size()), CV_8UC1, const_cast<uint8_t*>(data.data()));
    bgr = cv::imdecode(encoded, cv::IMREAD_COLOR, &bgr);
  } catch (const cv::Exception& e) {
    return std::string("JPEG does not decode: ") + e.what();
  }
  if (bgr.empty() || bgr.type() != CV_8UC3) return "JPEG does not decode (" + std::to_string(data.size()) + " bytes)";
  // BGR -> RGB in one pass (cv::cvtColor costs ~0.5 ms here right after a decode, its parallel
  // dispatch; the loop ~0.05 ms): swapped in place, or while copying into a new buffer.
  const bool decoded_in_place = in_place && bgr.data == frame.rgb.data();
  if (!decoded_in_place) {
    frame.width = bgr.cols;
    frame.height = bgr.rows;
    frame.rgb.resize(static_cast<size_t>(bgr.cols) * bgr.rows * 3);
  }
  uint8_t* out = frame.rgb.data();
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* in = bgr.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, in += 3, out += 3) {
      const uint8_t b = in[0], g = in[1], r = in[2];
      out[0] = r, out[1] = g, out[2] = b;
    }
  }
  return "";
}

}  // namespace aeroact::observation
