// Top views of the table-cleaning scene (OpenCV images, BGR): the zones, the drop box, the robot
// and the objects; and an episode of the behaviour drawn over it.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "affordflow/sim/table_scene.h"

namespace affordflow::sim {

/// A top view: the zones, the drop box, the objects (outlined in their zone's colour, numbered)
/// and the robot, 800 px per metre; far from the robot is up, its right is right.
cv::Mat table_top_view(const TableZones& zones, const std::vector<TableObject>& objects);

/// The pixel of the point (x, y) of R in table_top_view's image.
cv::Point table_top_pixel(double x, double y);

/// One action drawn on an episode's picture.
struct PictureStep {
  std::string label;  ///< e.g. "3 drag rake0"
  cv::Point2d seen;   ///< where the robot saw the target (x, y in R)
  bool failed = false;
  std::vector<cv::Point2d> positions;  ///< every object's (x, y) after it; NaN = in the box
};

/// The episode: the start scene, each object's path through the steps (a line per moved object),
/// each step's number at its target, failed steps in red, and `title` at the top.
cv::Mat table_episode_view(const TableZones& zones, const std::vector<TableObject>& start,
                           const std::vector<PictureStep>& steps, const std::string& title);

}  // namespace affordflow::sim
