#include "nmc/render/topdown_map.h"

#include <algorithm>
#include <cmath>

#include "nmc/core/check.h"
#include "nmc/sim/bounds.h"
#include "nmc/sim/catalog.h"

namespace nmc::render {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-6;

constexpr Rgb kBackground = {255, 255, 255};
constexpr Rgb kWall = {40, 40, 46};
constexpr Rgb kRailing = {120, 120, 124};
constexpr Rgb kDoorJamb = {150, 90, 40};
constexpr Rgb kOutline = {30, 30, 30};
constexpr Rgb kHalo = {250, 250, 250};
constexpr Rgb kText = {20, 20, 20};
constexpr Rgb kLabelBox = {255, 255, 255};
constexpr Rgb kStart = {30, 180, 60};
constexpr Rgb kEnd = {220, 30, 30};
constexpr Rgb kMarker = {200, 0, 200};
constexpr Rgb kDefaultPath = {0, 120, 255};

// Pastels indexed by RoomType; balcony and patio in outdoor green/grey.
constexpr Rgb kRoomFill[sim::kNumRoomTypes] = {
    {252, 236, 170},  // living room: yellow
    {196, 214, 250},  // bedroom: blue
    {250, 196, 186},  // kitchen: salmon
    {252, 214, 160},  // dining room: orange
    {180, 232, 238},  // bathroom: cyan
    {218, 200, 246},  // gym: lavender
    {212, 212, 212},  // garage: grey
    {200, 218, 196},  // balcony: grey-green
    {180, 216, 168},  // patio: green
    {244, 240, 230},  // hallway: off-white
    {242, 200, 236},  // office: magenta
    {226, 210, 180},  // laundry room: beige
};

constexpr Rgb kSegmentPalette[] = {
    {230, 100, 0},  {60, 60, 200},  {150, 60, 200}, {0, 150, 150},
    {215, 40, 150}, {130, 85, 35},  {120, 140, 0},  {90, 90, 90},
};
constexpr int kNumSegmentColors =
    static_cast<int>(sizeof(kSegmentPalette) / sizeof(kSegmentPalette[0]));

// Integer rectangle of pixels, inclusive bounds; empty if x0 > x1 or y0 > y1.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  bool Empty() const { return x0 > x1 || y0 > y1; }
  int Width() const { return x1 - x0 + 1; }
  int Height() const { return y1 - y0 + 1; }
  PixelRect Inflated(int m) const { return {x0 - m, y0 - m, x1 + m, y1 + m}; }
};

// Pixels whose centres lie in [a, b) along one axis: first and last index.
void PixelSpan(double a, double b, int* first, int* last) {
  *first = static_cast<int>(std::ceil(a - 0.5));
  *last = static_cast<int>(std::ceil(b - 0.5)) - 1;
}

// The pixels whose centres lie in the continuous rectangle [px0, px1) x
// [py0, py1).
PixelRect ToPixelRect(double px0, double py0, double px1, double py1) {
  PixelRect r;
  PixelSpan(std::min(px0, px1), std::max(px0, px1), &r.x0, &r.x1);
  PixelSpan(std::min(py0, py1), std::max(py0, py1), &r.y0, &r.y1);
  return r;
}

PixelRect WorldToPixelRect(const MapProjection& proj, const sim::Rect& w) {
  double px0, py0, px1, py1;
  proj.ToPixel(w.x0, w.z0, &px0, &py0);
  proj.ToPixel(w.x1, w.z1, &px1, &py1);
  return ToPixelRect(px0, py0, px1, py1);
}

PixelRect Intersect(const PixelRect& a, const PixelRect& b) {
  return {std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1),
          std::min(a.y1, b.y1)};
}

// Grows `r` symmetrically to at least `w` x `h` pixels.
PixelRect AtLeast(PixelRect r, int w, int h) {
  if (r.Width() < w) {
    const int c = (r.x0 + r.x1) / 2;
    r.x0 = c - (w - 1) / 2;
    r.x1 = r.x0 + w - 1;
  }
  if (r.Height() < h) {
    const int c = (r.y0 + r.y1) / 2;
    r.y0 = c - (h - 1) / 2;
    r.y1 = r.y0 + h - 1;
  }
  return r;
}

void Fill(Image* img, const PixelRect& r, Rgb c) {
  if (!r.Empty()) FillRect(img, r.x0, r.y0, r.x1, r.y1, c);
}

void Outline(Image* img, const PixelRect& r, Rgb c) {
  if (!r.Empty()) DrawRect(img, r.x0, r.y0, r.x1, r.y1, c);
}

void BlendRect(Image* img, const PixelRect& r, Rgb c, float alpha) {
  for (int y = r.y0; y <= r.y1; ++y)
    for (int x = r.x0; x <= r.x1; ++x) img->Blend(x, y, c, alpha);
}

// Perceived brightness in [0, 255].
double Luminance(Rgb c) { return 0.299 * c.r + 0.587 * c.g + 0.114 * c.b; }

// Dark text/marks on light colours, white on dark ones.
Rgb ContrastColor(Rgb c) {
  return Luminance(c) > 140 ? kOutline : Rgb{255, 255, 255};
}

std::string SpacedName(std::string name) {
  std::replace(name.begin(), name.end(), '_', ' ');
  return name;
}

// stb_easy_font glyphs span about 8 of the 12 rows TextSize reports for a
// line (ascent 7 plus a row); use the visible height to centre text.
int GlyphHeight(int scale) { return 8 * scale; }

bool Overlap(const PixelRect& a, const PixelRect& b) {
  return !Intersect(a, b).Empty();
}

// Draws `text` centred on (cx, cy) over a translucent padded box with a thin
// outline; returns the box.
PixelRect DrawLabel(Image* img, double cx, double cy, const std::string& text,
                    int scale) {
  int w = 0, h = 0;
  TextSize(text, scale, &w, &h);
  const int gh = GlyphHeight(scale);
  const int x = static_cast<int>(std::lround(cx - 0.5 * w));
  const int y = static_cast<int>(std::lround(cy - 0.5 * gh));
  const int pad = 2 * scale;
  const PixelRect box = {x - pad, y - pad, x + w + pad - 1,
                         y + gh + pad - 1};
  BlendRect(img, box, kLabelBox, 0.85f);
  Outline(img, box, {120, 120, 120});
  DrawText(img, x, y, text, kText, scale);
  return box;
}

// Subtracts the closed intervals `holes` from [a, b]; returns what is left.
std::vector<std::pair<double, double>> Subtract(
    double a, double b, std::vector<std::pair<double, double>> holes) {
  std::sort(holes.begin(), holes.end());
  std::vector<std::pair<double, double>> out;
  double cur = a;
  for (const auto& [h0, h1] : holes) {
    if (h1 <= cur) continue;
    if (h0 >= b) break;
    if (h0 > cur) out.push_back({cur, h0});
    cur = std::max(cur, h1);
  }
  if (cur < b) out.push_back({cur, b});
  return out;
}

// Draws the walls along the four edges of `cell` as bands `thickness_px`
// wide centred on the edges, leaving out every door opening on them.
void DrawCellWalls(Image* img, const MapProjection& proj,
                   const sim::House& house, const sim::Rect& cell,
                   double thickness_px, Rgb color) {
  const double half_m = 0.5 * thickness_px / proj.pixels_per_m;
  // Vertical edges (constant x), then horizontal ones (constant z).
  for (const double ex : {cell.x0, cell.x1}) {
    std::vector<std::pair<double, double>> holes;
    for (const sim::Door& d : house.doors)
      if (d.Vertical() && std::abs(d.x0 - ex) < kEps)
        holes.push_back({d.z0, d.z1});
    for (const auto& [s0, s1] :
         Subtract(cell.z0 - half_m, cell.z1 + half_m, holes))
      Fill(img, WorldToPixelRect(proj, {ex - half_m, s0, ex + half_m, s1}),
           color);
  }
  for (const double ez : {cell.z0, cell.z1}) {
    std::vector<std::pair<double, double>> holes;
    for (const sim::Door& d : house.doors)
      if (!d.Vertical() && std::abs(d.z0 - ez) < kEps)
        holes.push_back({d.x0, d.x1});
    for (const auto& [s0, s1] :
         Subtract(cell.x0 - half_m, cell.x1 + half_m, holes))
      Fill(img, WorldToPixelRect(proj, {s0, ez - half_m, s1, ez + half_m}),
           color);
  }
}

// A brown tick across the wall at each end of the door's opening.
void DrawDoorJambs(Image* img, const MapProjection& proj, const sim::Door& d,
                   double wall_px) {
  const double reach = 0.5 * wall_px + 3;  // pixels either side of the wall
  for (int end = 0; end < 2; ++end) {
    double px, py;
    proj.ToPixel(end == 0 ? d.x0 : d.x1, end == 0 ? d.z0 : d.z1, &px, &py);
    // Two pixels thick, on the wall side of the end point.
    const double inward = end == 0 ? -2 : 2;
    if (d.Vertical())
      Fill(img, ToPixelRect(px - reach, py, px + reach, py + inward),
           kDoorJamb);
    else
      Fill(img, ToPixelRect(px, py - reach, px + inward, py + reach),
           kDoorJamb);
  }
}

// Number of objects below object i through its support chain.
int SupportDepth(const sim::House& house, int i) {
  int depth = 0;
  const int n = static_cast<int>(house.objects.size());
  for (int s = house.objects[i].support; s >= 0 && s < n && depth <= n;
       s = house.objects[s].support)
    ++depth;
  return depth;
}

// The pixel rectangle object i is drawn in: its footprint, at least 3 px a
// side; an object on a support is kept 3 px inside the support's rectangle
// so that both stay visible.
// `levels` bounds the recursion down the support chain (against cycles).
PixelRect ObjectPixelRect(const sim::House& house, const MapProjection& proj,
                          int i, int levels = 8) {
  const sim::Object& o = house.objects[i];
  PixelRect r = AtLeast(WorldToPixelRect(proj, o.Footprint()), 3, 3);
  const int n = static_cast<int>(house.objects.size());
  if (levels > 0 && o.support >= 0 && o.support < n && o.support != i) {
    const PixelRect inner =
        ObjectPixelRect(house, proj, o.support, levels - 1).Inflated(-3);
    const PixelRect clipped = Intersect(r, inner);
    if (!inner.Empty() && !clipped.Empty()) r = AtLeast(clipped, 3, 3);
  }
  return r;
}

void DrawObject(Image* img, const sim::House& house, const MapProjection& proj,
                int i) {
  const sim::Object& o = house.objects[i];
  const PixelRect r = ObjectPixelRect(house, proj, i);
  const Rgb color = sim::ColorRgb(o.color);
  if (o.support >= 0) Outline(img, r.Inflated(1), kHalo);
  Fill(img, r, color);
  Outline(img, r, kOutline);

  // The front mark: a bar along the middle half of the front edge, inside
  // the footprint where there is room, else just outside it.
  double fx, fz;
  sim::FrontDirection(o.quarter_turns, &fx, &fz);
  const bool along_x = fz != 0;  // the front edge runs along x
  const int edge_len = along_x ? r.Width() : r.Height();
  const int across = along_x ? r.Height() : r.Width();
  const int a0 = (along_x ? r.x0 : r.y0) + edge_len / 4;
  const int a1 = (along_x ? r.x0 : r.y0) + edge_len - 1 - edge_len / 4;
  const bool inside = across >= 8;
  const Rgb mark = inside ? ContrastColor(color) : kOutline;
  PixelRect bar;
  if (along_x) {
    const int y = fz > 0 ? (inside ? r.y1 - 2 : r.y1 + 1)
                         : (inside ? r.y0 + 1 : r.y0 - 2);
    bar = {a0, y, a1, y + 1};
  } else {
    const int x = fx > 0 ? (inside ? r.x1 - 2 : r.x1 + 1)
                         : (inside ? r.x0 + 1 : r.x0 - 2);
    bar = {x, a0, x + 1, a1};
  }
  Fill(img, bar, mark);
}

// Draws object i's type name next to it: right of its footprint (of its
// bottom support's, for an object on a support), else left, below or above,
// whichever first stays in the image and clear of the boxes in `taken`, else
// the one that overlaps the fewest of them. Adds the label's box to `taken`.
void DrawObjectLabel(Image* img, const sim::House& house,
                     const MapProjection& proj, int i,
                     std::vector<PixelRect>* taken) {
  const sim::Object& o = house.objects[i];
  const auto& catalog = sim::ObjectCatalog();
  const std::string name =
      o.type >= 0 && o.type < static_cast<int>(catalog.size())
          ? SpacedName(catalog[o.type].name)
          : "object " + std::to_string(o.type);
  const int n = static_cast<int>(house.objects.size());
  int anchor = i;
  for (int k = 0; k < 8 && house.objects[anchor].support >= 0 &&
                  house.objects[anchor].support < n;
       ++k)
    anchor = house.objects[anchor].support;
  const PixelRect r = ObjectPixelRect(house, proj, anchor);
  int w = 0, h = 0;
  TextSize(name, 1, &w, &h);
  const int gh = GlyphHeight(1);
  const int cx = (r.x0 + r.x1) / 2 - w / 2, cy = (r.y0 + r.y1) / 2 - gh / 2;
  const int candidates[4][2] = {{r.x1 + 4, cy},
                                {r.x0 - 4 - w, cy},
                                {cx, r.y1 + 4},
                                {cx, r.y0 - 4 - gh}};
  const PixelRect image_rect = {0, 0, img->width - 1, img->height - 1};
  int best = 0, fewest = -1;
  for (int c = 0; c < 4 && fewest != 0; ++c) {
    const int x = candidates[c][0], y = candidates[c][1];
    const PixelRect box = {x - 1, y - 1, x + w, y + gh};
    if (box.x0 < 0 || box.y0 < 0 || box.x1 > image_rect.x1 ||
        box.y1 > image_rect.y1)
      continue;
    int overlaps = 0;
    for (const PixelRect& t : *taken) overlaps += Overlap(box, t);
    if (fewest < 0 || overlaps < fewest) {
      fewest = overlaps;
      best = c;
    }
  }
  const int x = candidates[best][0], y = candidates[best][1];
  const PixelRect box = {x - 1, y - 1, x + w, y + gh};
  BlendRect(img, box, kLabelBox, 0.7f);
  DrawText(img, x, y, name, kText, 1);
  taken->push_back(box);
}

void DrawMarker(Image* img, double px, double py, double radius) {
  FillCircle(img, px, py, radius + 1.5, kOutline);
  FillCircle(img, px, py, radius, kMarker);
  FillCircle(img, px, py, radius * 0.62, {255, 255, 255});
  FillCircle(img, px, py, radius * 0.3, kMarker);
}

void DrawHeadingTick(Image* img, double px, double py, double yaw_deg,
                     double length, Rgb c) {
  const double a = yaw_deg * kPi / 180.0;
  DrawLine(img, px, py, px + length * std::cos(a), py + length * std::sin(a),
           c, 3);
}

void DrawPath(Image* img, const MapProjection& proj, const MapOptions& opt) {
  const auto& path = opt.path;
  if (path.empty()) return;
  const double ppm = opt.pixels_per_m;
  std::vector<double> px(path.size()), py(path.size());
  for (size_t i = 0; i < path.size(); ++i)
    proj.ToPixel(path[i].x, path[i].z, &px[i], &py[i]);
  const int line_px = ppm >= 60 ? 3 : 2;
  for (size_t i = 1; i < path.size(); ++i)
    DrawLine(img, px[i - 1], py[i - 1], px[i], py[i],
             SegmentColor(path[i].segment), line_px);
  const double dot_r = std::max(1.5, 0.05 * ppm);
  for (size_t i = 0; i < path.size(); ++i)
    FillCircle(img, px[i], py[i], dot_r, SegmentColor(path[i].segment));

  const double step = 360.0 / opt.num_headings;
  const double tick = std::max(10.0, 0.4 * ppm);
  const double end_r = std::max(4.0, 0.12 * ppm);
  auto pose_mark = [&](size_t i, Rgb c) {
    DrawHeadingTick(img, px[i], py[i], path[i].heading_index * step, tick,
                    kOutline);
    FillCircle(img, px[i], py[i], end_r + 1.5, kOutline);
    FillCircle(img, px[i], py[i], end_r, c);
  };
  if (path.size() > 1) pose_mark(path.size() - 1, kEnd);
  pose_mark(0, kStart);
}

// Draws the segment legend in the image corner that hides the fewest path
// poses and markers (the top-left one on ties).
void DrawLegend(Image* img, const MapProjection& proj, const MapOptions& opt,
                int scale) {
  const std::vector<std::string>& labels = opt.segment_labels;
  if (labels.empty()) return;
  const int gh = GlyphHeight(scale);
  const int row = gh + 4 * scale;
  const int swatch = gh;
  int text_w = 0;
  for (const std::string& s : labels) {
    int w = 0, h = 0;
    TextSize(s, scale, &w, &h);
    text_w = std::max(text_w, w);
  }
  const int pad = 3 * scale;
  const int box_w = 2 * pad + swatch + 3 * scale + text_w;
  const int box_h = 2 * pad + row * static_cast<int>(labels.size()) - 4 * scale;
  std::vector<std::pair<double, double>> points = opt.markers;
  for (const MapPathPoint& q : opt.path) points.push_back({q.x, q.z});
  int x0 = 4, y0 = 4, fewest = -1;
  for (const int cy : {4, img->height - 4 - box_h})
    for (const int cx : {4, img->width - 4 - box_w}) {
      const PixelRect b = {cx, cy, cx + box_w - 1, cy + box_h - 1};
      int hidden = 0;
      for (const auto& [x, z] : points) {
        double px, py;
        proj.ToPixel(x, z, &px, &py);
        hidden += Overlap(b.Inflated(8), ToPixelRect(px, py, px + 1, py + 1));
      }
      if (fewest < 0 || hidden < fewest) {
        fewest = hidden;
        x0 = cx;
        y0 = cy;
      }
    }
  const PixelRect box = {x0, y0, x0 + box_w - 1, y0 + box_h - 1};
  BlendRect(img, box, kLabelBox, 0.9f);
  Outline(img, box, {120, 120, 120});
  for (size_t i = 0; i < labels.size(); ++i) {
    const int y = y0 + pad + row * static_cast<int>(i);
    const int x = x0 + pad;
    Fill(img, {x, y, x + swatch - 1, y + swatch - 1},
         SegmentColor(static_cast<int>(i)));
    Outline(img, {x, y, x + swatch - 1, y + swatch - 1}, kOutline);
    DrawText(img, x + swatch + 3 * scale, y, labels[i], kText, scale);
  }
}

}  // namespace

void MapProjection::ToPixel(double x, double z, double* px,
                            double* py) const {
  *px = (x - x0) * pixels_per_m + margin_px;
  *py = (z - z0) * pixels_per_m + margin_px;
}

void MapProjection::ToWorld(double px, double py, double* x,
                            double* z) const {
  *x = (px - margin_px) / pixels_per_m + x0;
  *z = (py - margin_px) / pixels_per_m + z0;
}

MapProjection MakeMapProjection(const sim::House& house,
                                const MapOptions& options) {
  NMC_CHECK_MSG(options.pixels_per_m > 0 && std::isfinite(options.pixels_per_m),
                "pixels_per_m = " << options.pixels_per_m);
  NMC_CHECK_MSG(options.margin_px >= 0, "margin_px = " << options.margin_px);
  const sim::Rect b = house.Bounds();
  MapProjection p;
  p.x0 = b.x0;
  p.z0 = b.z0;
  p.pixels_per_m = options.pixels_per_m;
  p.margin_px = options.margin_px;
  const double w = std::ceil(b.Width() * options.pixels_per_m - kEps);
  const double h = std::ceil(b.Depth() * options.pixels_per_m - kEps);
  NMC_CHECK_MSG(w >= 0 && h >= 0 && (w + 2 * p.margin_px) *
                                            (h + 2 * p.margin_px) <= 2e8,
                "map too large: " << w << " x " << h << " px");
  p.width = static_cast<int>(w) + 2 * p.margin_px;
  p.height = static_cast<int>(h) + 2 * p.margin_px;
  return p;
}

Rgb SegmentColor(int segment) {
  if (segment < 0) return kDefaultPath;
  return kSegmentPalette[segment % kNumSegmentColors];
}

Rgb RoomFillColor(sim::RoomType t) {
  const int i = static_cast<int>(t);
  NMC_CHECK(i >= 0 && i < sim::kNumRoomTypes);
  return kRoomFill[i];
}

Image RenderTopDownMap(const sim::House& house, const MapOptions& options) {
  NMC_CHECK_MSG(options.num_headings > 0,
                "num_headings = " << options.num_headings);
  NMC_CHECK_MSG(options.text_scale >= 0,
                "text_scale = " << options.text_scale);
  // Path points and markers may come from a trace file or Python: checked
  // here, before any becomes a pixel coordinate.
  for (size_t i = 0; i < options.path.size(); ++i)
    sim::CheckPointInHouse(house, options.path[i].x, options.path[i].z,
                           "path point " + std::to_string(i));
  for (size_t i = 0; i < options.markers.size(); ++i)
    sim::CheckPointInHouse(house, options.markers[i].first, options.markers[i].second,
                           "marker " + std::to_string(i));
  const MapProjection proj = MakeMapProjection(house, options);
  Image img(proj.width, proj.height, kBackground);
  const double ppm = options.pixels_per_m;
  const int text_scale = options.text_scale > 0 ? options.text_scale
                         : ppm >= 80           ? 2
                                               : 1;

  // Floors.
  for (const sim::Room& room : house.rooms)
    Fill(&img, WorldToPixelRect(proj, room.cell), RoomFillColor(room.type));

  // Walls: outdoor railings first so that full walls shared with indoor
  // rooms are drawn over them.
  const double wall_px = std::max(2.0, house.wall_thickness_m * ppm);
  const double railing_px = std::max(2.0, 0.5 * wall_px);
  for (const sim::Room& room : house.rooms)
    if (sim::IsOutdoor(room.type))
      DrawCellWalls(&img, proj, house, room.cell, railing_px, kRailing);
  for (const sim::Room& room : house.rooms)
    if (!sim::IsOutdoor(room.type))
      DrawCellWalls(&img, proj, house, room.cell, wall_px, kWall);
  for (const sim::Door& d : house.doors) DrawDoorJambs(&img, proj, d, wall_px);

  // Objects, supports before what stands on them.
  const int n = static_cast<int>(house.objects.size());
  std::vector<int> order(n);
  std::vector<int> depth(n);
  for (int i = 0; i < n; ++i) {
    order[i] = i;
    depth[i] = SupportDepth(house, i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return depth[a] < depth[b]; });
  if (options.draw_objects)
    for (int i : order) DrawObject(&img, house, proj, i);

  std::vector<PixelRect> labels;  // boxes object labels should keep clear of
  if (options.label_rooms)
    for (const sim::Room& room : house.rooms) {
      double cx, cy;
      proj.ToPixel(room.cell.CenterX(), room.cell.CenterZ(), &cx, &cy);
      labels.push_back(DrawLabel(&img, cx, cy,
                                 SpacedName(sim::RoomTypeName(room.type)),
                                 text_scale));
    }
  if (options.draw_objects && options.label_objects) {
    for (int i = 0; i < n; ++i)
      labels.push_back(ObjectPixelRect(house, proj, i));
    for (int i : order) DrawObjectLabel(&img, house, proj, i, &labels);
  }

  const double marker_r = std::max(5.0, 0.15 * ppm);
  for (const auto& [mx, mz] : options.markers) {
    double px, py;
    proj.ToPixel(mx, mz, &px, &py);
    DrawMarker(&img, px, py, marker_r);
  }
  DrawPath(&img, proj, options);
  DrawLegend(&img, proj, options, text_scale);
  return img;
}

}  // namespace nmc::render
