// The driver-view renderer: draws, with OpenCV polygon fills, the sky (gradient, clouds), the
// skyline, the ground (fields), the road (asphalt blocks, wheel tracks, shoulders, edge lines,
// dashed lane lines), guard rails, walls, roadside objects and the traffic cars, far to near, in
// 8-bit gray. Everything fades into the horizon haze with distance and is drawn only up to the
// track's fog distance, where the haze is complete, so objects fade in smoothly rather than pop.
// It draws at `supersample` times the output size without anti-aliasing and averages down
// (cv::INTER_AREA), which anti-aliases every edge without seams between adjacent polygons.
// Flat shading and no pixel noise keep the PNGs small.
#pragma once
#include <opencv2/core.hpp>
#include <vector>

#include "core/sim/camera.hpp"
#include "core/sim/painter.hpp"
#include "core/sim/scenery.hpp"
#include "core/sim/track.hpp"
#include "core/sim/traffic.hpp"

namespace gd::sim {

class Renderer {
 public:
  Renderer(const Track& track, int width, int height, const CameraSpec& spec, int supersample = 2);

  // Draws the view of `eye` (a camera at the output size, posed at the ego) into `out`
  // (CV_8UC1, width x height). `eye_s` is a nearby road coordinate of the eye (a search hint).
  // `labels`, when given, receives the PixelClass of each output pixel.
  void render(const Camera& eye, double eye_s, const std::vector<Car>& cars, cv::Mat& out, cv::Mat* labels);

  double draw_distance() const { return track_.style().light.fog_distance; }

 private:
  struct Item {
    double depth;
    int kind;  // 0 scenery, 1 car, 2 strip
    int index;
  };
  struct Strip {
    double s0, s1;
    int side;
    int kind;  // 0 guard rail, 1 wall, 2 median barrier
  };

  const Track& track_;
  const Lighting& light_;
  int width_, height_, ss_;
  Camera cam_;  // at the supersampled size
  double sun_[3];
  cv::Mat background_, background_labels_, canvas_, canvas_labels_;
  std::vector<SceneryObject> scenery_;
  std::vector<Strip> strips_;
  std::vector<Item> items_;
  std::vector<double> uv_, bounds_;
  Painter painter_;
  double eye_s_ = 0;

  void build_background();
  double fog(double z) const;
  int hazed(double tone, double z) const;
  double face_light(double nx, double ny, double nz) const;
  int lit(double tone, double nx, double ny, double nz, double z) const;

  void draw_clouds();
  void draw_skyline();
  void draw_fields();
  void draw_road();
  void draw_shadows(const std::vector<Car>& cars);
  void collect_items(const std::vector<Car>& cars);
  void draw_scenery(const SceneryObject& o, double z);
  void draw_car(const Car& c, double z);
  void draw_strip(const Strip& st, double z);

  // A box in a local frame (origin, forward and right unit vectors on the ground): the faces the
  // camera sees, shaded by the sun. Extents along forward [x0,x1], right [y0,y1], up [z0,z1].
  void draw_box(double ox, double oy, double fx, double fy, double x0, double x1, double y0, double y1, double z0,
                double z1, double tone, double z_fog, PixelClass cls, bool shaded = true);
  void local_quad(double ox, double oy, double fx, double fy, const double (*p)[3], int tone, PixelClass cls);
};

}  // namespace gd::sim
