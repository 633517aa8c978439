#include "core/gaze/saliency_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/util/fast_log.hpp"
#include "core/util/problem.hpp"

namespace gd {

const char* to_string(SaliencyIssue issue) {
  switch (issue) {
    case SaliencyIssue::empty_map:
      return "empty_map";
    case SaliencyIssue::constant_map:
      return "constant_map";
    case SaliencyIssue::no_fixations:
      return "no_fixations";
    case SaliencyIssue::fixations_outside:
      return "fixations_outside";
    case SaliencyIssue::every_pixel_fixated:
      return "every_pixel_fixated";
  }
  return "unknown";
}

namespace {

[[noreturn]] void programmer_error(const char* where, const std::string& what) {
  throw std::invalid_argument(std::string(where) + ": " + what);
}

std::string size_str(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

void require_same_size(const SaliencyMap& real, const SaliencyMap& estimated, const char* where) {
  if (real.size() != estimated.size() || real.pixels() == 0)
    programmer_error(where, "maps must be prepared at one size, found " + size_str(real.size()) + " and " +
                                size_str(estimated.size()));
}

void require_grid(const SaliencyMap& map, const FixationMap& f, const char* where) {
  if (f.width != map.width() || f.height != map.height() || map.pixels() == 0)
    programmer_error(where, "fixations are on a " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                                " grid, the map is " + size_str(map.size()));
}

// "estimated map is empty (all zeros)" / "... is constant"
SaliencyWarning flat_warning(const SaliencyMap& m, const std::string& consequence) {
  if (m.all_zero()) return {SaliencyIssue::empty_map, m.role() + " is empty (all zeros): " + consequence};
  return {SaliencyIssue::constant_map, m.role() + " is constant: " + consequence};
}

MetricResult not_available_without_fixations(const FixationMap& f, const char* metric) {
  MetricResult r;
  std::string why = f.points == 0 ? "no fixation points were given"
                                  : "none of the " + std::to_string(f.points) + " fixation points is inside [0,1]";
  r.warnings.push_back({SaliencyIssue::no_fixations, std::string(metric) + " is not available: " + why});
  return r;
}

void note_outside(const FixationMap& f, MetricResult& r) {
  if (f.outside > 0 && !f.pixels.empty())
    r.warnings.push_back({SaliencyIssue::fixations_outside, std::to_string(f.outside) + " of " +
                                                                std::to_string(f.points) +
                                                                " fixation points are outside [0,1] and were skipped"});
}

template <class Point>
FixationMap fixation_map_impl(const std::vector<Point>& points, int width, int height) {
  if (width <= 0 || height <= 0)
    programmer_error("fixation_map", "grid must not be empty, found " + size_str({width, height}));
  FixationMap f;
  f.width = width;
  f.height = height;
  f.points = static_cast<long>(points.size());
  f.pixels.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double x = points[i].x, y = points[i].y;
    if (!std::isfinite(x) || !std::isfinite(y))
      throw InputError(
          "", 0, "fixation point " + std::to_string(i + 1),
          "expected finite normalised coordinates, found (" + std::to_string(x) + ", " + std::to_string(y) + ")");
    if (x < 0 || x > 1 || y < 0 || y > 1) {
      ++f.outside;
      continue;
    }
    const int c = std::min(width - 1, static_cast<int>(std::floor(x * width)));
    const int r = std::min(height - 1, static_cast<int>(std::floor(y * height)));
    f.pixels.push_back(r * width + c);
  }
  std::sort(f.pixels.begin(), f.pixels.end());
  f.pixels.erase(std::unique(f.pixels.begin(), f.pixels.end()), f.pixels.end());
  return f;
}

}  // namespace

FixationMap fixation_map(const std::vector<NormalisedPoint>& points, int width, int height) {
  return fixation_map_impl(points, width, height);
}

FixationMap fixation_map(const std::vector<GazePoint>& points, int width, int height) {
  return fixation_map_impl(points, width, height);
}

void resize_bilinear(const cv::Mat& src, cv::Mat& dst, int width, int height) {
  if (src.empty() || src.channels() != 1 || width <= 0 || height <= 0)
    programmer_error("resize_bilinear", "expected a single-channel map and a positive size");
  cv::Mat s = src;
  if (s.depth() != CV_64F) src.convertTo(s, CV_64F);  // rows are read through ptr(), so any step works
  if (s.data == dst.data) s = s.clone();              // in-place call
  dst.create(height, width, CV_64F);
  if (s.cols == width && s.rows == height) {
    s.copyTo(dst);
    return;
  }
  // Source coordinate of destination pixel d: (d + 0.5) * scale - 0.5, clamped to the first and last
  // pixel (a weight of 0 beyond them), as cv::resize INTER_LINEAR and torch align_corners=False.
  struct Tap {
    int i0, i1;
    double a;
  };
  auto taps = [](int dst_n, int src_n) {
    std::vector<Tap> t(static_cast<std::size_t>(dst_n));
    const double scale = static_cast<double>(src_n) / dst_n;
    for (int d = 0; d < dst_n; ++d) {
      double f = (d + 0.5) * scale - 0.5;
      int i0 = static_cast<int>(std::floor(f));
      double a = f - i0;
      if (i0 < 0) {
        i0 = 0;
        a = 0;
      }
      if (i0 >= src_n - 1) {
        i0 = src_n - 1;
        a = 0;
      }
      t[static_cast<std::size_t>(d)] = {i0, std::min(i0 + 1, src_n - 1), a};
    }
    return t;
  };
  const std::vector<Tap> tx = taps(width, s.cols), ty = taps(height, s.rows);
  for (int y = 0; y < height; ++y) {
    const Tap& v = ty[static_cast<std::size_t>(y)];
    const double* r0 = s.ptr<double>(v.i0);
    const double* r1 = s.ptr<double>(v.i1);
    double* out = dst.ptr<double>(y);
    for (int x = 0; x < width; ++x) {
      const Tap& h = tx[static_cast<std::size_t>(x)];
      const double top = (1 - h.a) * r0[h.i0] + h.a * r0[h.i1];
      const double bottom = (1 - h.a) * r1[h.i0] + h.a * r1[h.i1];
      out[x] = (1 - v.a) * top + v.a * bottom;
    }
  }
}

namespace {

struct RangeSum {
  double lo, hi, sum;
  bool bad;  // a NaN, an infinity or a negative value
};

// One pass: min, max, sum, and whether any value is outside [0, inf). Branch-free, so it vectorises.
RangeSum range_sum(const double* d, long n) {
  RangeSum r{d[0], d[0], 0.0, false};
  for (long i = 0; i < n; ++i) {
    const double v = d[i];
    r.lo = std::min(r.lo, v);
    r.hi = std::max(r.hi, v);
    r.sum += v;
    r.bad |= !(v >= 0 && v <= std::numeric_limits<double>::max());
  }
  return r;
}

[[noreturn]] void refuse_first_bad_value(const cv::Mat& m, const std::string& role) {
  for (int r = 0; r < m.rows; ++r) {
    const double* row = m.ptr<double>(r);
    for (int c = 0; c < m.cols; ++c)
      if (!(row[c] >= 0 && std::isfinite(row[c])))
        throw InputError("", 0, role,
                         std::string("expected finite values >= 0, found ") +
                             (std::isnan(row[c]) ? "NaN" : std::to_string(row[c])) + " at row " + std::to_string(r) +
                             ", column " + std::to_string(c));
  }
  throw InputError("", 0, role, "expected finite values >= 0");
}

}  // namespace

void SaliencyMap::assign(const cv::Mat& map, std::string role, cv::Size size) {
  role_ = std::move(role);
  if (map.empty() || map.total() == 0)
    throw InputError("", 0, role_, "expected a map with at least one pixel, found none");
  if (map.channels() != 1)
    throw InputError("", 0, role_,
                     "expected a single-channel map, found " + std::to_string(map.channels()) + " channels");
  if (size.width <= 0 || size.height <= 0) size = map.size();
  const bool resize = size != map.size();
  // Converted to double at its own size (into data_ directly when no resize is needed), validated there so
  // that a bad value is named in the map's own coordinates, then resized.
  cv::Mat& converted = resize ? staging_ : data_;
  map.convertTo(converted, CV_64F);  // reuses the buffer when the size is unchanged
  RangeSum rs = range_sum(converted.ptr<double>(), static_cast<long>(converted.total()));
  if (rs.bad) refuse_first_bad_value(converted, role_);
  if (resize) {
    resize_bilinear(staging_, data_, size.width, size.height);
    rs = range_sum(data_.ptr<double>(), static_cast<long>(data_.total()));
  }
  double* d = data_.ptr<double>();
  const long n = static_cast<long>(data_.total());
  all_zero_ = !(rs.hi > 0);
  constant_ = rs.lo == rs.hi;
  // Divided by the sum when it is > 0 (an all-zero map stays zero), and the mean of the result.
  const double inv = rs.sum > 0 ? 1.0 / rs.sum : 1.0;
  double total = 0;
  for (long i = 0; i < n; ++i) {
    d[i] *= inv;
    total += d[i];
  }
  min_ = rs.lo * inv;
  max_ = rs.hi * inv;
  mean_ = total / static_cast<double>(n);
  double ss = 0;
  for (long i = 0; i < n; ++i) ss += (d[i] - mean_) * (d[i] - mean_);
  centred_ss_ = constant_ ? 0.0 : ss;
}

MetricResult kl_divergence(const SaliencyMap& real, const SaliencyMap& estimated) {
  require_same_size(real, estimated, "kl_divergence");
  MetricResult r;
  if (real.all_zero()) r.warnings.push_back(flat_warning(real, "KL is 0 by definition and compares nothing"));
  if (estimated.all_zero()) r.warnings.push_back(flat_warning(estimated, "KL is about log(1/eps) = 36"));
  const double* q = real.data();
  const double* p = estimated.data();
  const long n = real.pixels();
  // The log's argument is >= eps, a normal double, and <= 1 + 1/eps: log_positive_normal's domain. A pixel
  // with Q = 0 adds 0 * log(eps) = 0, so no branch is needed and the loop vectorises.
  double s = 0;
  for (long i = 0; i < n; ++i) s += q[i] * log_positive_normal(saliency_eps + q[i] / (p[i] + saliency_eps));
  r.value = s;
  return r;
}

MetricResult correlation_coefficient(const SaliencyMap& real, const SaliencyMap& estimated) {
  require_same_size(real, estimated, "correlation_coefficient");
  MetricResult r;
  if (real.constant() || estimated.constant()) {
    if (real.constant()) r.warnings.push_back(flat_warning(real, "CC is undefined, reported as 0"));
    if (estimated.constant()) r.warnings.push_back(flat_warning(estimated, "CC is undefined, reported as 0"));
    r.value = 0.0;
    return r;
  }
  const double* q = real.data();
  const double* p = estimated.data();
  const double mq = real.mean(), mp = estimated.mean();
  const long n = real.pixels();
  double cov = 0;
  for (long i = 0; i < n; ++i) cov += (q[i] - mq) * (p[i] - mp);
  r.value = std::clamp(cov / std::sqrt(real.centred_sum_squares() * estimated.centred_sum_squares()), -1.0, 1.0);
  return r;
}

MetricResult similarity(const SaliencyMap& real, const SaliencyMap& estimated) {
  require_same_size(real, estimated, "similarity");
  MetricResult r;
  const long n = real.pixels();
  // P' = (P - min P) / sum(P - min P): min-max then sum normalisation in one step. A zero map stays zero;
  // a constant non-zero map is the uniform distribution.
  struct Norm {
    double offset, scale, uniform;
    bool use_uniform;
  };
  auto norm = [&](const SaliencyMap& m) {
    if (m.all_zero()) {
      r.warnings.push_back(flat_warning(m, "it stays zero, so SIM = 0"));
      return Norm{0, 0, 0, true};
    }
    if (m.constant()) {
      r.warnings.push_back(flat_warning(m, "min-max normalisation is undefined; taken as uniform for SIM"));
      return Norm{0, 0, 1.0 / static_cast<double>(n), true};
    }
    double sum = 0;
    for (long i = 0; i < n; ++i) sum += m.data()[i] - m.min();
    return Norm{m.min(), 1.0 / sum, 0, false};
  };
  const Norm nq = norm(real), np = norm(estimated);
  const double* q = real.data();
  const double* p = estimated.data();
  double s = 0;
  for (long i = 0; i < n; ++i) {
    const double qi = nq.use_uniform ? nq.uniform : (q[i] - nq.offset) * nq.scale;
    const double pi = np.use_uniform ? np.uniform : (p[i] - np.offset) * np.scale;
    s += std::min(qi, pi);
  }
  r.value = s;
  return r;
}

MetricResult normalized_scanpath_saliency(const SaliencyMap& estimated, const FixationMap& fixations) {
  require_grid(estimated, fixations, "normalized_scanpath_saliency");
  if (fixations.pixels.empty()) return not_available_without_fixations(fixations, "NSS");
  MetricResult r;
  note_outside(fixations, r);
  if (estimated.constant()) {
    r.warnings.push_back(flat_warning(estimated, "its standard deviation is 0; NSS reported as 0"));
    r.value = 0.0;
    return r;
  }
  const double sd = std::sqrt(estimated.centred_sum_squares() / static_cast<double>(estimated.pixels() - 1));
  const double* p = estimated.data();
  double s = 0;
  for (int i : fixations.pixels) s += (p[i] - estimated.mean()) / sd;
  r.value = s / static_cast<double>(fixations.pixels.size());
  return r;
}

MetricResult auc_judd(const SaliencyMap& estimated, const FixationMap& fixations) {
  require_grid(estimated, fixations, "auc_judd");
  if (fixations.pixels.empty()) return not_available_without_fixations(fixations, "AUC-Judd");
  MetricResult r;
  note_outside(fixations, r);
  const long n = estimated.pixels();
  const long nf = static_cast<long>(fixations.pixels.size());
  if (nf == n) {
    r.warnings.push_back({SaliencyIssue::every_pixel_fixated,
                          "AUC-Judd is not available: every pixel is fixated, so there are no negatives"});
    return r;
  }
  if (estimated.constant()) {
    r.warnings.push_back(flat_warning(estimated, "every pixel ties; AUC-Judd reported as chance, 0.5"));
    r.value = 0.5;
    return r;
  }
  const double* p = estimated.data();
  std::vector<double> all(p, p + n), thresholds;
  std::sort(all.begin(), all.end());
  thresholds.reserve(static_cast<std::size_t>(nf));
  for (int i : fixations.pixels) thresholds.push_back(p[i]);
  std::sort(thresholds.begin(), thresholds.end(), std::greater<>());
  // ROC points (fp, tp) from (0,0) through one point per threshold to (1,1); area by trapezoids.
  double area = 0, fp_prev = 0, tp_prev = 0;
  for (long k = 1; k <= nf; ++k) {
    const double t = thresholds[static_cast<std::size_t>(k - 1)];
    const long above = n - (std::lower_bound(all.begin(), all.end(), t) - all.begin());  // #{P_i >= t}
    const double tp = static_cast<double>(k) / static_cast<double>(nf);
    const double fp = static_cast<double>(above - k) / static_cast<double>(n - nf);
    area += (fp - fp_prev) * (tp + tp_prev) / 2;
    fp_prev = fp;
    tp_prev = tp;
  }
  area += (1 - fp_prev) * (1 + tp_prev) / 2;
  r.value = area;
  return r;
}

MetricResult kl_divergence(const cv::Mat& real, const cv::Mat& estimated) {
  SaliencyMap q(real, "real map");
  return kl_divergence(q, SaliencyMap(estimated, "estimated map", q.size()));
}

MetricResult correlation_coefficient(const cv::Mat& real, const cv::Mat& estimated) {
  SaliencyMap q(real, "real map");
  return correlation_coefficient(q, SaliencyMap(estimated, "estimated map", q.size()));
}

MetricResult similarity(const cv::Mat& real, const cv::Mat& estimated) {
  SaliencyMap q(real, "real map");
  return similarity(q, SaliencyMap(estimated, "estimated map", q.size()));
}

MetricResult normalized_scanpath_saliency(const cv::Mat& estimated, cv::Size real_size, const FixationMap& fixations) {
  return normalized_scanpath_saliency(SaliencyMap(estimated, "estimated map", real_size), fixations);
}

MetricResult auc_judd(const cv::Mat& estimated, cv::Size real_size, const FixationMap& fixations) {
  return auc_judd(SaliencyMap(estimated, "estimated map", real_size), fixations);
}

SaliencyScores saliency_scores(const cv::Mat& real, const cv::Mat& estimated, const FixationMap* fixations,
                               const std::string& real_name, const std::string& estimated_name) {
  SaliencyMap q(real, real_name);
  SaliencyMap p(estimated, estimated_name, q.size());
  SaliencyScores s;
  s.size = q.size();
  s.kl = kl_divergence(q, p);
  s.cc = correlation_coefficient(q, p);
  s.sim = similarity(q, p);
  if (fixations) {
    s.fixated_pixels = static_cast<long>(fixations->pixels.size());
    s.nss = normalized_scanpath_saliency(p, *fixations);
    s.auc_judd = auc_judd(p, *fixations);
  } else {
    const std::string why = "no fixation points were given";
    s.nss.warnings.push_back({SaliencyIssue::no_fixations, "NSS is not available: " + why});
    s.auc_judd.warnings.push_back({SaliencyIssue::no_fixations, "AUC-Judd is not available: " + why});
  }
  return s;
}

}  // namespace gd
