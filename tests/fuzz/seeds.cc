// bodyspace_fuzz_seeds OUT: the seed corpora that come from the writers (OUT/<target>/...), so
// the seeds follow the formats as they change. tests/fuzz/run adds the files of the source tree
// (reference cells, URDFs, baselines, the tests' inline documents).

#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <sstream>
#include <vector>

#include "hw/simple_message.h"
#include "io/babble_log.h"
#include "io/body_model_format.h"
#include "io/frame_format.h"
#include "io/manifest.h"
#include "io/pcd_baseline.h"
#include "io/point_cloud.h"
#include "io/reward_field_format.h"
#include "io/space_map_format.h"

namespace fs = std::filesystem;
namespace io = bodyspace::io;
namespace sm = bodyspace::hw::simple_message;

namespace {

fs::path out_dir;

void Seed(const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(out_dir / target);
  std::ofstream out(out_dir / target / name, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

template <class Write>
std::string Text(Write write) {
  std::ostringstream out;
  write(out);
  return out.str();
}

void BabbleAndTracker() {
  io::BabbleLog log;
  log.Resize(5);
  for (int i = 0; i < 5; ++i) {
    log.t(i) = 1.7e9 + 0.1 * i;
    log.q.row(i).setConstant(0.1 * i - 0.2);
    log.tcp.row(i) << 0.3 + 0.01 * i, -0.1, 0.2;
    log.flange.row(i) << 0.3 + 0.01 * i, -0.1, 0.35;
  }
  Seed("babble_log_fuzz", "five_rows.csv",
       Text([&](std::ostream& o) { io::WriteBabbleLog(o, log); }));
  Seed("tracker_log_fuzz", "three_rows.csv",
       "t,x,y,z\n1700000000.000,0.3,-0.1,0.2\n1700000000.100,0.31,-0.1,0.2\n"
       "1700000000.25,0.32,-0.11,0.21\n");
}

void BodyModel() {
  io::BodyModelData m;
  m.arm = "tx90l";
  m.input_names = {"q1", "q2", "q3", "q4", "q5", "q6"};
  m.output_names = {"tcp_x", "tcp_y", "tcp_z"};
  m.input_offset = Eigen::VectorXd::Zero(6);
  m.input_scale = Eigen::VectorXd::Ones(6);
  m.output_offset = Eigen::VectorXd::Constant(3, 0.1);
  m.output_scale = Eigen::VectorXd::Constant(3, 0.5);
  m.domain_lower = Eigen::VectorXd::Constant(6, -1.0);
  m.domain_upper = Eigen::VectorXd::Constant(6, 1.0);
  m.layers.push_back(
      {"tanh", Eigen::MatrixXd::Constant(4, 6, 0.25), Eigen::VectorXd::Constant(4, 0.1)});
  m.layers.push_back({"linear", Eigen::MatrixXd::Constant(3, 4, -0.5), Eigen::VectorXd::Zero(3)});
  Seed("body_model_fuzz", "small.txt", Text([&](std::ostream& o) { io::WriteBodyModel(o, m); }));
}

void SpaceMapAndRewards() {
  io::Points3 nodes(6, 3);
  for (int i = 0; i < 6; ++i) nodes.row(i) << 0.1 * i, 0.05 * i, 0.2;
  const std::vector<io::SpaceMapEdge> edges = {{1, 0, 0}, {2, 1, 3}, {5, 2, 40}, {4, 3, 1}};
  Seed("space_map_nodes_fuzz", "six.csv",
       Text([&](std::ostream& o) { io::WriteSpaceMapNodes(o, nodes); }));
  Seed("space_map_edges_fuzz", "four.mtx",
       Text([&](std::ostream& o) { io::WriteSpaceMapEdges(o, 6, edges); }));
  Eigen::VectorXd rewards(6);
  rewards << 0.1, 0.2, 0.0, 0.3, 0.25, 0.15;
  Seed("reward_field_fuzz", "six.csv",
       Text([&](std::ostream& o) { io::WriteRewardValues(o, rewards); }));
}

void FrameAndClouds(const fs::path& work) {
  io::Frame f;
  f.camera.width = 4;
  f.camera.height = 3;
  f.camera.fx = f.camera.fy = 5.0;
  f.camera.cx = 1.5;
  f.camera.cy = 1.0;
  f.color = cv::Mat(3, 4, CV_8UC3, cv::Scalar(10, 200, 30));
  f.depth = cv::Mat(3, 4, CV_32FC1, cv::Scalar(1.0));
  f.cloud = io::Points3::Constant(12, 3, 0.5);
  f.cloud.row(0).setConstant(std::numeric_limits<double>::quiet_NaN());
  const fs::path dir = work / "frame";
  fs::create_directories(dir);
  io::WriteFrameFiles(dir, f);
  // frame_fuzz: the first byte chooses the file (its kFiles order), the rest is the content.
  const char* files[] = {io::kFrameColorFile, io::kFrameDepthFile, io::kFrameCameraFile,
                         io::kFrameCloudFile};
  for (int i = 0; i < 4; ++i) {
    Seed("frame_fuzz", files[i], std::string(1, static_cast<char>(i)) + Slurp(dir / files[i]));
  }
  Seed("frame_fuzz", "depth_2.png", std::string(1, '\4') + Slurp(dir / io::kFrameDepthFile));
  Seed("camera_fuzz", "camera.json", Slurp(dir / io::kFrameCameraFile));
  Seed("pcd_fuzz", "organised.pcd", Slurp(dir / io::kFrameCloudFile));

  io::Points3 points(5, 3);
  for (int i = 0; i < 5; ++i) points.row(i) << 0.1 * i, -0.2, 0.3 + 0.01 * i;
  io::WritePcd((work / "binary.pcd").string(), points);
  Seed("pcd_fuzz", "binary.pcd", Slurp(work / "binary.pcd"));
  std::vector<float> xyz;
  for (int i = 0; i < 5; ++i) xyz.insert(xyz.end(), {0.1f * i, -0.2f, 0.3f});
  io::baseline::WritePcdXyz((work / "ascii.pcd").string(), xyz, 5, 1, true,
                            io::baseline::PcdEncoding::kAscii);
  Seed("pcd_fuzz", "ascii.pcd", Slurp(work / "ascii.pcd"));
  io::baseline::WritePcdXyz((work / "compressed.pcd").string(), xyz, 5, 1, true,
                            io::baseline::PcdEncoding::kBinaryCompressed);
  Seed("pcd_fuzz", "compressed.pcd", Slurp(work / "compressed.pcd"));
}

void Manifest(const fs::path& work) {
  // manifest_fuzz's directory holds data.csv with exactly this content.
  io::ArtifactWriter w(work / "babble", "babble", true);
  std::ofstream(w.PathFor("data.csv"), std::ios::binary) << "x\n1\n";
  w.manifest().metrics = {{"arm", "tx90l"}, {"samples", 1}};
  const fs::path committed = w.Commit();
  Seed("manifest_fuzz", "babble.json", Slurp(committed / "manifest.json"));
}

void SimpleMessages() {
  sm::JointTrajPt pt;
  pt.sequence = 3;
  pt.joints = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
  pt.velocity = 0.5f;
  pt.duration = 1.25f;
  sm::JointPosition pos;
  pos.joints = pt.joints;
  sm::JointFeedback fb;
  fb.valid_fields = sm::JointFeedback::kTime | sm::JointFeedback::kPosition;
  fb.positions = pt.joints;
  sm::RobotStatus status;
  status.drives_powered = 1;
  const std::vector<std::pair<std::string, sm::Message>> messages = {
      {"joint_traj_pt", sm::Encode(pt, sm::CommType::kRequest)},
      {"joint_position", sm::Encode(pos)},
      {"joint_feedback", sm::Encode(fb)},
      {"status", sm::Encode(status)},
      {"ping", sm::Message{static_cast<std::int32_t>(sm::MsgType::kPing),
                           sm::CommType::kRequest,
                           sm::ReplyCode::kInvalid,
                           {}}}};
  std::string stream;
  for (const auto& [name, m] : messages) {
    const std::vector<std::uint8_t> frame = sm::EncodeFrame(m);
    const std::string bytes(frame.begin(), frame.end());
    Seed("simple_message_fuzz", name, bytes);
    stream += bytes;
  }
  Seed("simple_message_fuzz", "stream", stream);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: bodyspace_fuzz_seeds OUT_DIR\n";
    return 2;
  }
  out_dir = argv[1];
  const fs::path work = out_dir / ".work";
  fs::remove_all(work);
  fs::create_directories(work);
  BabbleAndTracker();
  BodyModel();
  SpaceMapAndRewards();
  FrameAndClouds(work);
  Manifest(work);
  SimpleMessages();
  fs::remove_all(work);
  return 0;
}
