#include "aeroact/observation/pixels.hpp"

#include <stdexcept>
#include <string>

namespace aeroact::observation {

std::vector<uint8_t> area_downsample(const std::vector<uint8_t>& rgb, int width, int height, int factor) {
  if (factor < 1 || width % factor || height % factor)
    throw std::invalid_argument("area_downsample: " + std::to_string(width) + "x" + std::to_string(height) +
                                " is not a multiple of " + std::to_string(factor));
  if (rgb.size() != static_cast<size_t>(width) * height * 3)
    throw std::invalid_argument("area_downsample: the image is not width x height x 3 bytes");
  const int w = width / factor, h = height / factor, n = factor * factor;
  std::vector<uint8_t> out(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        int sum = 0;
        for (int dy = 0; dy < factor; ++dy)
          for (int dx = 0; dx < factor; ++dx)
            sum += rgb[(static_cast<size_t>(y * factor + dy) * width + (x * factor + dx)) * 3 + c];
        out[(static_cast<size_t>(y) * w + x) * 3 + c] = static_cast<uint8_t>((sum + n / 2) / n);  // rounded
      }
  return out;
}

}  // namespace aeroact::observation
