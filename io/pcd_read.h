#pragma once

// PCL's PCD reading for io/'s readers (point_cloud.cc, frame_format.cc), guarded: the header is
// read and checked before PCL touches the data, and PCL's own exceptions become an Error naming
// the file. PCL alone throws std::out_of_range on some broken FIELDS lines, indexes an empty
// cloud (undefined behaviour) when the header announces no points, and allocates whatever the
// header announces before it reads a point.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <string>

namespace bodyspace::io {

// `what` names the expected file in errors ("PCD", "an organised PCD"); an expected width and
// height (> 0) are checked against the header before the data is read.
pcl::PointCloud<pcl::PointXYZ> ReadPcdCloud(const std::string& path, const std::string& what,
                                            int expected_width = 0, int expected_height = 0);

}  // namespace bodyspace::io
