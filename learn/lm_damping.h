#pragma once

#include <memory>
#include <string>

namespace bodyspace::learn {

enum class LmDampingKind {
  kTrainlm,  // MATLAB trainlm: mu / 10 on success, mu x 10 on failure
  kNielsen,  // Nielsen (1999): mu scaled by the gain ratio, doubling growth on failure
};
const char* ToString(LmDampingKind kind);
// Accepts "trainlm" and "nielsen"; returns false on anything else.
bool ParseLmDampingKind(const std::string& text, LmDampingKind* kind);

struct LmDampingOptions {
  LmDampingKind kind = LmDampingKind::kTrainlm;
  double initial_mu = 1e-3;  // damping of the first trial (dimensionless, like trainlm's mu)
  double mu_decrease = 0.1;  // trainlm: factor after an accepted step, in (0, 1)
  double mu_increase = 10;   // trainlm: factor after a rejected step, > 1
  double mu_max = 1e10;      // training stops when the damping would exceed this
  double mu_min = 1e-20;     // the damping never falls below this (keeps J^T J + mu D regular)

  bool IsValid(std::string* error) const;
};

// How the Levenberg-Marquardt damping mu changes from trial to trial. The solver asks for mu,
// solves (J^T J + mu D) h = -J^T e, and reports the gain ratio rho = actual / predicted decrease
// of the squared error; the strategy says whether the step is taken and moves mu.
class LmDamping {
 public:
  virtual ~LmDamping() = default;
  static std::unique_ptr<LmDamping> Create(const LmDampingOptions& options);

  virtual double mu() const = 0;
  // Returns true when the step is accepted. A failed factorisation is reported as rho = -inf.
  virtual bool Update(double rho) = 0;
  // The damping has grown past mu_max: no step will be found.
  virtual bool Exhausted() const = 0;
};

}  // namespace bodyspace::learn
