// 8-bit RGB images, PNG output and a few drawing primitives (for maps,
// overlays and side-by-side debug images).
#ifndef NMC_CORE_IMAGE_H_
#define NMC_CORE_IMAGE_H_

#include <cstdint>
#include <string>
#include <vector>

namespace nmc {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

// A row-major RGB8 image; pixel (x, y) is at data[(y * width + x) * 3].
struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> data;

  Image() = default;
  Image(int w, int h, Rgb fill = {});
  Rgb Get(int x, int y) const;
  // Sets a pixel; silently ignores coordinates outside the image.
  void Set(int x, int y, Rgb c);
  // Alpha-blends c over the pixel (alpha in [0, 1]).
  void Blend(int x, int y, Rgb c, float alpha);
};

// `img` encoded as PNG. Requires a non-empty image.
std::string EncodePng(const Image& img);
// Writes `img` as PNG to `path` atomically. Throws InputError on failure.
void SavePng(const std::string& path, const Image& img);

// Reads a PNG (for tests and tools). Throws InputError on failure.
Image LoadPng(const std::string& path);

// Drawing. Coordinates are pixels; everything is clipped to the image.
void FillRect(Image* img, int x0, int y0, int x1, int y1, Rgb c);
void DrawRect(Image* img, int x0, int y0, int x1, int y1, Rgb c);
void DrawLine(Image* img, double x0, double y0, double x1, double y1, Rgb c,
              int thickness = 1);
void FillCircle(Image* img, double cx, double cy, double radius, Rgb c);
// Draws `text` with its top-left corner at (x, y); scale 1 is about 7 px tall.
void DrawText(Image* img, int x, int y, const std::string& text, Rgb c,
              int scale = 1);
// Width and height in pixels that DrawText would use.
void TextSize(const std::string& text, int scale, int* w, int* h);
// `text` in lines that DrawText draws at most `max_width` pixels wide:
// broken after spaces, '[' or '_' where it can be, else between
// characters, so that no label is cut off at an image's edge.
std::vector<std::string> WrapText(const std::string& text, int scale, int max_width);
// Pastes src into dst with its top-left corner at (x, y).
void Paste(Image* dst, const Image& src, int x, int y);
// Nearest-neighbour upscale by an integer factor.
Image Upscale(const Image& src, int factor);

}  // namespace nmc

#endif  // NMC_CORE_IMAGE_H_
