#include "nmc/core/image.h"

#include <stb_easy_font.h>
#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>

#include "nmc/core/check.h"
#include "nmc/core/file_io.h"

namespace nmc {

Image::Image(int w, int h, Rgb fill) : width(w), height(h) {
  NMC_CHECK(w >= 0 && h >= 0);
  data.resize(static_cast<size_t>(w) * h * 3);
  for (size_t i = 0; i < data.size(); i += 3) {
    data[i] = fill.r;
    data[i + 1] = fill.g;
    data[i + 2] = fill.b;
  }
}

Rgb Image::Get(int x, int y) const {
  const size_t i = (static_cast<size_t>(y) * width + x) * 3;
  return {data[i], data[i + 1], data[i + 2]};
}

void Image::Set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  const size_t i = (static_cast<size_t>(y) * width + x) * 3;
  data[i] = c.r;
  data[i + 1] = c.g;
  data[i + 2] = c.b;
}

void Image::Blend(int x, int y, Rgb c, float a) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  const size_t i = (static_cast<size_t>(y) * width + x) * 3;
  data[i] = static_cast<uint8_t>(data[i] * (1 - a) + c.r * a);
  data[i + 1] = static_cast<uint8_t>(data[i + 1] * (1 - a) + c.g * a);
  data[i + 2] = static_cast<uint8_t>(data[i + 2] * (1 - a) + c.b * a);
}

static void AppendBytes(void* ctx, void* bytes, int size) {
  auto* out = static_cast<std::string*>(ctx);
  out->append(static_cast<const char*>(bytes), size);
}

std::string EncodePng(const Image& img) {
  NMC_CHECK(img.width > 0 && img.height > 0 &&
            img.data.size() == static_cast<size_t>(img.width) * img.height * 3);
  std::string encoded;
  NMC_CHECK(stbi_write_png_to_func(AppendBytes, &encoded, img.width, img.height, 3,
                                   img.data.data(), img.width * 3));
  return encoded;
}

void SavePng(const std::string& path, const Image& img) { WriteFileAtomic(path, EncodePng(img)); }

Image LoadPng(const std::string& path) {
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(path.c_str(), &w, &h, &n, 3);
  if (!px) ThrowInputError(path, "", "cannot decode PNG");
  Image img(w, h);
  std::copy(px, px + static_cast<size_t>(w) * h * 3, img.data.begin());
  stbi_image_free(px);
  return img;
}

void FillRect(Image* img, int x0, int y0, int x1, int y1, Rgb c) {
  if (x0 > x1) std::swap(x0, x1);
  if (y0 > y1) std::swap(y0, y1);
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, img->width - 1);
  y1 = std::min(y1, img->height - 1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) img->Set(x, y, c);
}

void DrawRect(Image* img, int x0, int y0, int x1, int y1, Rgb c) {
  DrawLine(img, x0, y0, x1, y0, c);
  DrawLine(img, x1, y0, x1, y1, c);
  DrawLine(img, x1, y1, x0, y1, c);
  DrawLine(img, x0, y1, x0, y0, c);
}

namespace {

// Clips the segment (x0, y0)-(x1, y1) to [lo_x, hi_x] x [lo_y, hi_y]
// (Liang-Barsky). False when nothing of it is inside, or it is not finite.
bool ClipSegment(double lo_x, double lo_y, double hi_x, double hi_y, double* x0, double* y0,
                 double* x1, double* y1) {
  if (!std::isfinite(*x0) || !std::isfinite(*y0) || !std::isfinite(*x1) || !std::isfinite(*y1))
    return false;
  const double dx = *x1 - *x0, dy = *y1 - *y0;
  double t0 = 0, t1 = 1;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {*x0 - lo_x, hi_x - *x0, *y0 - lo_y, hi_y - *y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  // Endpoints inside stay bit for bit what they were.
  if (t1 < 1) {
    *x1 = *x0 + t1 * dx;
    *y1 = *y0 + t1 * dy;
  }
  if (t0 > 0) {
    *x0 += t0 * dx;
    *y0 += t0 * dy;
  }
  return true;
}

}  // namespace

void DrawLine(Image* img, double x0, double y0, double x1, double y1, Rgb c,
              int thickness) {
  const int r = thickness / 2;
  // Only the part that can touch the image is walked (a far endpoint would
  // otherwise take billions of steps or overflow the pixel coordinates).
  if (!ClipSegment(-r - 1.0, -r - 1.0, img->width + r + 1.0, img->height + r + 1.0, &x0, &y0, &x1,
                   &y1))
    return;
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int steps = std::max(1, static_cast<int>(std::ceil(len * 2)));
  for (int i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const int x = static_cast<int>(std::lround(x0 + (x1 - x0) * t));
    const int y = static_cast<int>(std::lround(y0 + (y1 - y0) * t));
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) img->Set(x + dx, y + dy, c);
  }
}

void FillCircle(Image* img, double cx, double cy, double radius, Rgb c) {
  if (!std::isfinite(cx) || !std::isfinite(cy) || !std::isfinite(radius)) return;
  // The bounding box clipped to the image in floating point, before any
  // conversion to int can overflow.
  const double lo_x = std::max(std::floor(cx - radius), 0.0);
  const double hi_x = std::min(std::ceil(cx + radius), img->width - 1.0);
  const double lo_y = std::max(std::floor(cy - radius), 0.0);
  const double hi_y = std::min(std::ceil(cy + radius), img->height - 1.0);
  if (lo_x > hi_x || lo_y > hi_y) return;
  for (int y = static_cast<int>(lo_y); y <= static_cast<int>(hi_y); ++y)
    for (int x = static_cast<int>(lo_x); x <= static_cast<int>(hi_x); ++x)
      if ((x + 0.5 - cx) * (x + 0.5 - cx) + (y + 0.5 - cy) * (y + 0.5 - cy) <=
          radius * radius)
        img->Set(x, y, c);
}

// stb_easy_font emits quads (4 vertices of x, y, z, colour; 16 bytes each).
void DrawText(Image* img, int x, int y, const std::string& text, Rgb c,
              int scale) {
  static thread_local std::vector<char> buffer(1 << 16);
  std::string t = text;
  const int quads = stb_easy_font_print(0, 0, t.data(), nullptr, buffer.data(),
                                        static_cast<int>(buffer.size()));
  for (int q = 0; q < quads; ++q) {
    const float* v = reinterpret_cast<const float*>(buffer.data() + q * 64);
    const float qx0 = v[0], qy0 = v[1], qx1 = v[8], qy1 = v[9];
    FillRect(img, x + static_cast<int>(qx0 * scale),
             y + static_cast<int>(qy0 * scale),
             x + static_cast<int>(qx1 * scale) - 1,
             y + static_cast<int>(qy1 * scale) - 1, c);
  }
}

void TextSize(const std::string& text, int scale, int* w, int* h) {
  std::string t = text;
  *w = stb_easy_font_width(t.data()) * scale;
  *h = stb_easy_font_height(t.data()) * scale;
}

std::vector<std::string> WrapText(const std::string& text, int scale, int max_width) {
  auto width = [scale](const std::string& s) {
    int w = 0, h = 0;
    TextSize(s, scale, &w, &h);
    return w;
  };
  std::vector<std::string> lines;
  std::string rest = text;
  while (!rest.empty()) {
    if (width(rest) <= max_width) {
      lines.push_back(rest);
      break;
    }
    // The longest prefix that fits, preferring to end after a break mark.
    size_t fit = 1;
    while (fit < rest.size() && width(rest.substr(0, fit + 1)) <= max_width) ++fit;
    size_t cut = fit;
    for (size_t i = fit; i > 0; --i)
      if (rest[i - 1] == ' ' || rest[i - 1] == '[' || rest[i - 1] == '_') {
        cut = i;
        break;
      }
    std::string line = rest.substr(0, cut);
    while (!line.empty() && line.back() == ' ') line.pop_back();
    lines.push_back(line);
    rest = rest.substr(cut);
    while (!rest.empty() && rest.front() == ' ') rest.erase(0, 1);
  }
  if (lines.empty()) lines.push_back("");
  return lines;
}

void Paste(Image* dst, const Image& src, int x, int y) {
  for (int j = 0; j < src.height; ++j)
    for (int i = 0; i < src.width; ++i) dst->Set(x + i, y + j, src.Get(i, j));
}

Image Upscale(const Image& src, int factor) {
  NMC_CHECK(factor >= 1);
  Image out(src.width * factor, src.height * factor);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      out.Set(x, y, src.Get(x / factor, y / factor));
  return out;
}

}  // namespace nmc
