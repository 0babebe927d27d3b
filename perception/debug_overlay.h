#pragma once

#include <opencv2/core/mat.hpp>
#include <vector>

#include "io/catalogue.h"
#include "io/frame_format.h"
#include "perception/perceive.h"

namespace bodyspace::perception {

// The frame's colour image with every detection drawn over it through the frame's camera: the
// outline of its top, its id and confidence, and each hole of a stand as a ring (green: filled,
// red: empty). Points the pipeline could not explain are not drawn.
cv::Mat DrawDetections(const io::Frame& frame, const io::Catalogue& catalogue,
                       const std::vector<Detection>& detections);

}  // namespace bodyspace::perception
