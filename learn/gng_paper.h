#pragma once

#include <Eigen/Core>
#include <random>

#include "learn/gng.h"
#include "learn/space_map.h"

namespace bodyspace::learn {

// The growing neural gas of Bhat & Mohan 2018 ("Acquisition of the Peripersonal
// Representation", steps a-g):
//   (a) one neuron;  (c) winner i = argmin ||s_i - S||;
//   (d) tau_e * d(error_i)/dt = -error_i + (1 - G(||s_i - S||)); grow a neuron at S when
//       error_i > v;
//   (e) s_i += e_w (S - s_i), s_n += e_n (S - s_n) for the winner's neighbours;
//   (f) connect winners (age 0), age the winner's other edges, prune those older than age_max;
//   (g) remove neurons left without connections.
//
// How the error term is read. Literally, G is the normalised Gaussian with sigma_e = 1:
// G(d) <= 1/sqrt(2 pi) = 0.399, so 1 - G >= 0.6 > v = 0.25 whatever the distance, the filter
// always climbs past the vigilance and every neuron spawns on its third win: the map grows
// without bound. The rule only works with a kernel whose peak is 1 and whose width is a
// length of the workspace. So, here:
//   * G(d) = exp(-d^2 / (2 sigma_e^2)), peak 1: the mismatch 1 - G lies in [0, 1), 0 for a
//     perfect match, and v = 0.25 means "the winner is farther than 0.76 sigma_e" (where
//     1 - G = 0.25), averaged over its recent wins. Neurons settle about where most signals
//     find one within that distance, so sigma_e sets the map's resolution;
//   * sigma_e = 1 is read in units of the babbled space: sigma_e = k V^(1/3), V the volume the
//     training points occupy (counted in 5 cm cubes), k = 0.084. Why not a fixed length: the
//     paper's two arms differ in size (the TX is the smaller robot) yet got maps of 478 and 476
//     neurons, i.e. the resolution followed the space each covered; and with a fixed width the
//     map's size follows the babbled volume instead. On the simulated cell's 10,000-sample logs
//     a fixed 30 mm gives the TX90L, which reaches the whole tray layer (V = 0.066 m^3),
//     626-647 neurons and the RX130B (0.050 m^3) 469-480, not both within the paper's size;
//     scaled, both get 439-487 (tests/bench/gng_bench.cc). On the original maps' extent (cell.md,
//     0.57 x 0.46 x 0.13 m) k = 0.084 means sigma_e = 29 mm and gives 485-491 neurons with a
//     median edge of 39.5 mm: the original maps' 478 neurons and 40 mm. A fixed width in metres
//     (sigma_e > 0) is there for a required resolution;
//   * the filter runs in the neuron's own time: error_i moves by 1/tau_e towards the current
//     mismatch each time i wins and is held otherwise. Decaying every neuron at each signal
//     (500 neurons, one win in 500 signals) would keep every error near zero and nothing
//     would grow;
//   * a neuron that spawns a new one keeps error_after_growth of its error (reset by default:
//     its region has just been split);
//   * the new neuron is connected to the winner, so it is not a "dead neuron" of step (g)
//     before it has won once; (g) removes only neurons whose last edge was just pruned.
//
// Edges (step f): the paper connects "successive best winning neurons k and i" and cites
// Fritzke's rule, which connects the best and second-best unit of one signal. The default,
// kBestAndSecond, is Fritzke's: it gives the Delaunay neighbourhood the value field and the
// topographic error need, whatever order the points come in. kSuccessiveWinners links the
// winners of consecutive babbling points instead (edges along the arm's movements, as sparse
// as the original maps' mean degree of 3.5); max_link_distance keeps gaps out.
class PaperGng final : public GngLearner {
 public:
  explicit PaperGng(const PaperGngOptions& options, std::uint64_t seed);

  void Initialise(const Points3& samples) override;
  void Present(const Eigen::Vector3d& signal) override;
  void BreakSequence() override { previous_ = -1; }
  GngStrategy strategy() const override { return GngStrategy::kPaper; }

  nlohmann::json ResolvedParameters() const override;

  // The mismatch 1 - G(d) the filter is driven with (after Initialise()).
  double Mismatch(double distance) const;
  // The kernel width in use, m, and the occupied volume it was derived from (0 when fixed).
  double sigma_e() const { return sigma_e_; }
  double occupied_volume() const { return occupied_volume_; }

 private:
  PaperGngOptions options_;
  std::mt19937_64 rng_;
  double sigma_e_ = 0.0;
  double occupied_volume_ = 0.0;  // m^3
  double inv_two_sigma2_ = 0.0;
  int previous_ = -1;  // winner of the previous signal (after growth: the new neuron)
  Eigen::Vector3d previous_signal_ = Eigen::Vector3d::Zero();
  std::vector<int> orphans_;
};

// Volume (m^3) of the cubes of side `voxel` (m) that hold at least one of `points`.
double OccupiedVolume(const Points3& points, double voxel);

}  // namespace bodyspace::learn
