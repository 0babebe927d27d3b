#pragma once

#include <filesystem>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "io/manifest.h"
#include "io/point_cloud.h"

namespace bodyspace::io {

// A space map (a growing neural gas of one arm's peripersonal space) on disk is an artifact
// directory of kind "space-map" with
//   nodes.csv  header "x,y,z", then one row per neuron: its sensory weight in m (world frame);
//   edges.mtx  the lateral connections as a symmetric N x N Matrix Market coordinate matrix
//              (lower triangle, 1-based), value = the edge's age in signals. SuiteSparse
//              (cholmod_read_sparse) and SciPy (scipy.io.mmread) read it as it is;
//   manifest.json with metrics["format"] = kSpaceMapFormat.
inline constexpr const char* kSpaceMapFormat = "bodyspace.space-map/1";
inline constexpr const char* kSpaceMapKind = "space-map";
inline constexpr const char* kSpaceMapNodesFile = "nodes.csv";
inline constexpr const char* kSpaceMapEdgesFile = "edges.mtx";

// One lateral connection; neurons are 0-based here (the file is 1-based, as Matrix Market is).
struct SpaceMapEdge {
  int a = 0;
  int b = 0;
  int age = 0;  // signals since the connection was last refreshed
};

// The plain content of a space map, without any learning state.
struct SpaceMapFiles {
  Points3 nodes;  // N x 3, m
  std::vector<SpaceMapEdge> edges;
};

// nodes.csv. The reader checks the header, three fields per row, numbers that are finite and
// within 10 m of the origin, and at least one row; errors name `source` and the line.
void WriteSpaceMapNodes(std::ostream& out, const Points3& nodes);
Points3 ReadSpaceMapNodes(std::istream& in, const std::string& source);

// edges.mtx. The reader checks the banner (matrix coordinate real|integer symmetric), the size
// line (square, equal to `expected_nodes`; negative skips that check), the entry count, 1-based
// indices within range, no diagonal entries, every edge stored once (either triangle), and ages
// that are finite, non-negative whole numbers; errors name `source` and the line.
void WriteSpaceMapEdges(std::ostream& out, int num_nodes, const std::vector<SpaceMapEdge>& edges);
std::vector<SpaceMapEdge> ReadSpaceMapEdges(std::istream& in, const std::string& source,
                                            int expected_nodes);

// Both files into `dir` (each written atomically), e.g. an ArtifactWriter's staging directory.
// Edges are checked as the reader would (indices, duplicates) so a bad map is never written.
void WriteSpaceMapFiles(const std::filesystem::path& dir, const SpaceMapFiles& map);
// Both files of `dir` without a manifest (tests, hand-made maps); cross-checks the node count.
SpaceMapFiles ReadSpaceMapFiles(const std::filesystem::path& dir);
// A committed artifact: verifies the manifest (kind, hashes, format tag), then reads both files.
// `manifest` receives the manifest when not null.
SpaceMapFiles ReadSpaceMapArtifact(const std::filesystem::path& dir, Manifest* manifest = nullptr);

}  // namespace bodyspace::io
