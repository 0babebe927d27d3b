#include "learn/lm_damping.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace bodyspace::learn {

const char* ToString(LmDampingKind kind) {
  switch (kind) {
    case LmDampingKind::kTrainlm:
      return "trainlm";
    case LmDampingKind::kNielsen:
      return "nielsen";
  }
  return "unknown";
}

bool ParseLmDampingKind(const std::string& text, LmDampingKind* kind) {
  if (text == "trainlm") {
    *kind = LmDampingKind::kTrainlm;
  } else if (text == "nielsen") {
    *kind = LmDampingKind::kNielsen;
  } else {
    return false;
  }
  return true;
}

bool LmDampingOptions::IsValid(std::string* error) const {
  std::ostringstream out;
  if (!(initial_mu > 0) || !std::isfinite(initial_mu)) {
    out << "LmDampingOptions.initial_mu = " << initial_mu << ": must be finite and > 0";
  } else if (!(mu_decrease > 0 && mu_decrease < 1)) {
    out << "LmDampingOptions.mu_decrease = " << mu_decrease << ": must be in (0, 1)";
  } else if (!(mu_increase > 1) || !std::isfinite(mu_increase)) {
    out << "LmDampingOptions.mu_increase = " << mu_increase << ": must be finite and > 1";
  } else if (!(mu_max > initial_mu)) {
    out << "LmDampingOptions.mu_max = " << mu_max << ": must exceed initial_mu = " << initial_mu;
  } else if (!(mu_min > 0 && mu_min <= initial_mu)) {
    out << "LmDampingOptions.mu_min = " << mu_min << ": must be in (0, initial_mu]";
  } else {
    return true;
  }
  if (error) *error = out.str();
  return false;
}

namespace {

// MATLAB trainlm (Hagan & Menhaj 1994): any decrease is accepted.
class TrainlmDamping : public LmDamping {
 public:
  explicit TrainlmDamping(const LmDampingOptions& o) : o_(o), mu_(o.initial_mu) {}
  double mu() const override { return mu_; }
  bool Update(double rho) override {
    if (rho > 0) {
      mu_ = std::max(o_.mu_min, mu_ * o_.mu_decrease);
      return true;
    }
    mu_ *= o_.mu_increase;
    return false;
  }
  bool Exhausted() const override { return mu_ > o_.mu_max; }

 private:
  LmDampingOptions o_;
  double mu_;
};

// Nielsen (1999), as in Madsen, Nielsen & Tingleff, "Methods for non-linear least squares
// problems" (2004), eq. 2.21: a smooth mu update from the gain ratio, and repeated failures grow
// mu ever faster (nu doubles).
class NielsenDamping : public LmDamping {
 public:
  explicit NielsenDamping(const LmDampingOptions& o) : o_(o), mu_(o.initial_mu) {}
  double mu() const override { return mu_; }
  bool Update(double rho) override {
    if (rho > 0) {
      const double t = 2 * rho - 1;
      mu_ = std::max(o_.mu_min, mu_ * std::max(1.0 / 3.0, 1 - t * t * t));
      nu_ = 2;
      return true;
    }
    mu_ *= nu_;
    nu_ *= 2;
    return false;
  }
  bool Exhausted() const override { return mu_ > o_.mu_max; }

 private:
  LmDampingOptions o_;
  double mu_;
  double nu_ = 2;
};

}  // namespace

std::unique_ptr<LmDamping> LmDamping::Create(const LmDampingOptions& options) {
  switch (options.kind) {
    case LmDampingKind::kTrainlm:
      return std::make_unique<TrainlmDamping>(options);
    case LmDampingKind::kNielsen:
      return std::make_unique<NielsenDamping>(options);
  }
  return nullptr;
}

}  // namespace bodyspace::learn
