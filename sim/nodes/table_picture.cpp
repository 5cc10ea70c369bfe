#include "table_picture.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <utility>

namespace affordflow::sim {

namespace {
constexpr double kScale = 800, kXFar = -0.75, kXNear = 0.02, kYLeft = -0.68, kYRight = 0.42;
}  // namespace

cv::Point table_top_pixel(double x, double y) {
  return cv::Point(static_cast<int>(std::lround((y - kYLeft) * kScale)),
                   static_cast<int>(std::lround((x - kXFar) * kScale)));
}

cv::Mat table_top_view(const TableZones& z, const std::vector<TableObject>& objects) {
  cv::Mat img((kXNear - kXFar) * kScale, (kYRight - kYLeft) * kScale, CV_8UC3,
              cv::Scalar(235, 235, 235));
  const double s = kScale;
  auto px = [](double x, double y) { return table_top_pixel(x, y); };
  const cv::Scalar colour[5] = {{120, 200, 120},
                                {120, 200, 230},
                                {230, 170, 120},
                                {210, 140, 200},
                                {170, 170, 170}};  // BGR, per Zone
  auto zone = [&](double x0, double x1, double y0, double y1, Zone zn) {
    cv::rectangle(img, px(x0, y0), px(x1, y1), colour[static_cast<int>(zn)], cv::FILLED);
    cv::putText(img, zone_name(zn), px(0.5 * (x0 + x1), y0) + cv::Point(8, 5),
                cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  };
  zone(z.x_split, z.x_max, z.y_min, z.y_split, Zone::kTake);
  zone(z.x_split, z.x_max, z.y_split, z.y_max, Zone::kPush);
  zone(z.x_min, z.x_split, z.y_split, z.y_max, Zone::kToolRight);
  zone(z.x_min, z.x_split, z.y_min, z.y_split, Zone::kToolLeft);
  const Eigen::Vector2d b = z.drop_box_xy, h = 0.5 * z.drop_box_size.head<2>();
  cv::rectangle(img, px(b.x() - h.x(), b.y() - h.y()), px(b.x() + h.x(), b.y() + h.y()),
                cv::Scalar(60, 90, 140), 3);
  cv::putText(img, "drop box", px(b.x() + h.x(), b.y() - h.y()) + cv::Point(0, 18),
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(60, 90, 140), 1, cv::LINE_AA);
  cv::circle(img, px(0, 0), 14, cv::Scalar(80, 80, 80), cv::FILLED);
  cv::putText(img, "robot", px(0, 0) + cv::Point(20, -4), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  for (size_t i = 0; i < objects.size(); ++i) {
    const auto& o = objects[i];
    const cv::Scalar c = colour[static_cast<int>(z.zone_of(o.xy))] * 0.55;
    if (o.shape == "cylinder") {
      cv::circle(img, px(o.xy.x(), o.xy.y()), static_cast<int>(0.5 * o.size.x() * s), c, 3,
                 cv::LINE_AA);
    } else {
      const double a = o.yaw_deg * M_PI / 180.0;
      std::vector<cv::Point> corners;
      for (const auto& [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
        const double lx = 0.5 * sx * o.size.x(), ly = 0.5 * sy * o.size.y();
        corners.push_back(px(o.xy.x() + std::cos(a) * lx - std::sin(a) * ly,
                             o.xy.y() + std::sin(a) * lx + std::cos(a) * ly));
      }
      cv::polylines(img, corners, true, c, 3, cv::LINE_AA);
    }
    cv::putText(img, std::to_string(i), px(o.xy.x(), o.xy.y()) + cv::Point(-5, 5),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, c, 1, cv::LINE_AA);
  }
  return img;
}

cv::Mat table_episode_view(const TableZones& zones, const std::vector<TableObject>& start,
                           const std::vector<PictureStep>& steps, const std::string& title) {
  cv::Mat img = table_top_view(zones, start);
  const cv::Scalar path(40, 40, 40), fail(40, 40, 210), taken(60, 90, 140);
  std::vector<cv::Point2d> last;
  for (const auto& o : start) last.emplace_back(o.xy.x(), o.xy.y());
  for (const PictureStep& st : steps) {
    for (size_t i = 0; i < last.size() && i < st.positions.size(); ++i) {
      const cv::Point2d& a = last[i];
      const cv::Point2d& b = st.positions[i];
      if (std::isnan(a.x)) continue;
      if (std::isnan(b.x)) {  // taken: a dashed line towards the box would clutter; a cross
        const cv::Point p = table_top_pixel(a.x, a.y);
        cv::line(img, p + cv::Point(-7, -7), p + cv::Point(7, 7), taken, 2, cv::LINE_AA);
        cv::line(img, p + cv::Point(-7, 7), p + cv::Point(7, -7), taken, 2, cv::LINE_AA);
      } else if (std::hypot(b.x - a.x, b.y - a.y) > 0.003) {
        cv::arrowedLine(img, table_top_pixel(a.x, a.y), table_top_pixel(b.x, b.y), path, 2,
                        cv::LINE_AA, 0, 0.15);
      }
      last[i] = b;
    }
  }
  // Step numbers beside their targets, after the paths so they stay readable.
  for (const PictureStep& st : steps) {
    const cv::Point p = table_top_pixel(st.seen.x, st.seen.y) + cv::Point(10, -10);
    cv::putText(img, st.label, p, cv::FONT_HERSHEY_SIMPLEX, 0.42, st.failed ? fail : path, 1,
                cv::LINE_AA);
  }
  cv::putText(img, title, cv::Point(10, 22), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(20, 20, 20),
              1, cv::LINE_AA);
  return img;
}

}  // namespace affordflow::sim
