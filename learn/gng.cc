#include "learn/gng.h"

#include <cassert>
#include <cmath>
#include <sstream>

#include "learn/gng_fritzke.h"
#include "learn/gng_paper.h"

namespace bodyspace::learn {
namespace {

// Sets *error to "<field> = <value>: <rule>" and returns false.
template <typename T>
bool Fail(std::string* error, const char* field, T value, const char* rule) {
  if (error != nullptr) {
    std::ostringstream s;
    s << field << " = " << value << ": " << rule;
    *error = s.str();
  }
  return false;
}

}  // namespace

const char* ToString(GngStrategy strategy) {
  switch (strategy) {
    case GngStrategy::kPaper:
      return "paper";
    case GngStrategy::kFritzke:
      return "fritzke";
  }
  return "unknown";
}

bool ParseGngStrategy(const std::string& text, GngStrategy* strategy) {
  for (GngStrategy s : {GngStrategy::kPaper, GngStrategy::kFritzke}) {
    if (text == ToString(s)) {
      *strategy = s;
      return true;
    }
  }
  return false;
}

const char* ToString(GngEdgeRule rule) {
  switch (rule) {
    case GngEdgeRule::kBestAndSecond:
      return "best-and-second";
    case GngEdgeRule::kSuccessiveWinners:
      return "successive-winners";
    case GngEdgeRule::kBoth:
      return "both";
  }
  return "unknown";
}

bool ParseGngEdgeRule(const std::string& text, GngEdgeRule* rule) {
  for (GngEdgeRule r :
       {GngEdgeRule::kBestAndSecond, GngEdgeRule::kSuccessiveWinners, GngEdgeRule::kBoth}) {
    if (text == ToString(r)) {
      *rule = r;
      return true;
    }
  }
  return false;
}

bool PaperGngOptions::IsValid(std::string* error) const {
  if (!(tau_e >= 1.0 && std::isfinite(tau_e))) {
    return Fail(error, "paper.tau_e", tau_e, "must be finite and >= 1 (signals)");
  }
  if (!(vigilance > 0.0 && vigilance < 1.0)) {
    return Fail(error, "paper.vigilance", vigilance,
                "must lie in (0, 1): the mismatch 1 - G never reaches 1");
  }
  if (!(sigma_e >= 0.0 && sigma_e <= 10.0)) {
    return Fail(error, "paper.sigma_e", sigma_e, "must lie in [0, 10] m (0: automatic)");
  }
  if (!(sigma_e_scale > 0.0 && sigma_e_scale <= 1.0)) {
    return Fail(error, "paper.sigma_e_scale", sigma_e_scale, "must lie in (0, 1]");
  }
  if (!(occupancy_voxel > 0.0 && occupancy_voxel <= 10.0)) {
    return Fail(error, "paper.occupancy_voxel", occupancy_voxel, "must lie in (0, 10] m");
  }
  if (!(e_w > 0.0 && e_w <= 1.0)) return Fail(error, "paper.e_w", e_w, "must lie in (0, 1]");
  if (!(e_n >= 0.0 && e_n <= e_w)) {
    return Fail(error, "paper.e_n", e_n, "must lie in [0, e_w]");
  }
  if (age_max < 1) return Fail(error, "paper.age_max", age_max, "must be >= 1");
  if (!(max_link_distance > 0.0)) {
    return Fail(error, "paper.max_link_distance", max_link_distance, "must be > 0 m");
  }
  if (!(error_after_growth >= 0.0 && error_after_growth < 1.0)) {
    return Fail(error, "paper.error_after_growth", error_after_growth, "must lie in [0, 1)");
  }
  return true;
}

bool FritzkeGngOptions::IsValid(std::string* error) const {
  if (lambda < 1) return Fail(error, "fritzke.lambda", lambda, "must be >= 1");
  if (!(e_b > 0.0 && e_b <= 1.0)) return Fail(error, "fritzke.e_b", e_b, "must lie in (0, 1]");
  if (!(e_n >= 0.0 && e_n <= e_b)) {
    return Fail(error, "fritzke.e_n", e_n, "must lie in [0, e_b]");
  }
  if (!(alpha > 0.0 && alpha <= 1.0)) {
    return Fail(error, "fritzke.alpha", alpha, "must lie in (0, 1]");
  }
  if (age_max < 1) return Fail(error, "fritzke.age_max", age_max, "must be >= 1");
  if (!(decay > 0.0 && decay <= 1.0)) {
    return Fail(error, "fritzke.decay", decay, "must lie in (0, 1]");
  }
  if (max_neurons < 2) return Fail(error, "fritzke.max_neurons", max_neurons, "must be >= 2");
  return true;
}

bool GngOptions::IsValid(std::string* error) const {
  switch (strategy) {
    case GngStrategy::kPaper:
      return paper.IsValid(error);
    case GngStrategy::kFritzke:
      return fritzke.IsValid(error);
  }
  return Fail(error, "strategy", static_cast<int>(strategy), "unknown strategy");
}

std::unique_ptr<GngLearner> GngLearner::Create(const GngOptions& options) {
  assert(options.IsValid(nullptr));
  switch (options.strategy) {
    case GngStrategy::kPaper:
      return std::make_unique<PaperGng>(options.paper, options.seed);
    case GngStrategy::kFritzke:
      return std::make_unique<FritzkeGng>(options.fritzke, options.seed);
  }
  return nullptr;
}

void GngLearner::RemoveOrphans(std::vector<int>* orphans) {
  for (int id : *orphans) {
    // A neuron of the list may have been reconnected since, or listed twice.
    if (graph_.alive(id) && graph_.links(id).empty() && graph_.num_nodes() > 1) {
      graph_.RemoveNode(id);
      ++counters_.removed_neurons;
    }
  }
  orphans->clear();
}

}  // namespace bodyspace::learn
