#include "learn/value_field.h"

#include <cholmod.h>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <sstream>

#include "io/error.h"
#include "learn/space_metrics.h"

namespace bodyspace::learn {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

}  // namespace

const char* ToString(EdgeWeighting weighting) {
  switch (weighting) {
    case EdgeWeighting::kUnit:
      return "unit";
    case EdgeWeighting::kInverseLength:
      return "inverse-length";
  }
  return "unknown";
}

bool ParseEdgeWeighting(const std::string& text, EdgeWeighting* weighting) {
  for (EdgeWeighting w : {EdgeWeighting::kUnit, EdgeWeighting::kInverseLength}) {
    if (text == ToString(w)) {
      *weighting = w;
      return true;
    }
  }
  return false;
}

const char* ToString(PathStatus status) {
  switch (status) {
    case PathStatus::kNotRun:
      return "not run";
    case PathStatus::kReached:
      return "reached";
    case PathStatus::kUnreachable:
      return "unreachable";
    case PathStatus::kStuck:
      return "stuck";
    case PathStatus::kInvalidQuery:
      return "invalid query";
  }
  return "unknown";
}

bool ValueFieldOptions::IsValid(std::string* error) const {
  std::ostringstream s;
  if (!(screening > 0.0 && std::isfinite(screening))) {
    s << "screening = " << screening << ": must be > 0 (it keeps L + mu I positive definite)";
  } else if (refactor_interval < 1) {
    s << "refactor_interval = " << refactor_interval << ": must be >= 1";
  } else {
    return true;
  }
  if (error != nullptr) *error = s.str();
  return false;
}

struct ValueField::Impl {
  SpaceMap map;
  ValueFieldOptions options;
  int n = 0;
  // The unmodified system, per neuron: diagonal and (neighbour, weight) pairs.
  std::vector<double> diagonal;
  std::vector<std::vector<std::pair<int, double>>> couplings;

  std::vector<char> occupied;  // requested
  std::vector<char> applied;   // what the factor currently represents
  int updates_since_factorisation = 0;

  cholmod_common common;
  cholmod_factor* factor = nullptr;
  cholmod_dense* b = nullptr;
  cholmod_dense* x = nullptr;
  cholmod_dense* y = nullptr;  // cholmod_solve2 workspaces
  cholmod_dense* e = nullptr;
  std::vector<int> ordering;             // row of the permuted factor -> neuron
  std::vector<int> inverse_permutation;  // neuron -> row of the permuted factor
  ValueFieldStats stats;

  Impl(const SpaceMap& m, const ValueFieldOptions& o) : map(m), options(o), n(m.num_neurons()) {
    cholmod_start(&common);
    // Row modifications need a simplicial LDL' factor; a few hundred neurons gain nothing from
    // supernodes anyway.
    common.supernodal = CHOLMOD_SIMPLICIAL;
    common.final_ll = false;
    common.print = 0;
    // AMD alone: CHOLMOD's default also tries nested dissection, which costs more than the
    // whole factorisation of a few hundred neurons.
    common.nmethods = 1;
    common.method[0].ordering = CHOLMOD_AMD;
    common.postorder = true;
    BuildSystem();
    occupied.assign(static_cast<size_t>(n), 0);
    applied.assign(static_cast<size_t>(n), 0);
    b = cholmod_zeros(static_cast<size_t>(n), 1, CHOLMOD_REAL, &common);
    Require(b != nullptr, "ValueField", "CHOLMOD could not allocate the right-hand side");
    Factorise();
  }

  ~Impl() {
    cholmod_free_factor(&factor, &common);
    cholmod_free_dense(&b, &common);
    cholmod_free_dense(&x, &common);
    cholmod_free_dense(&y, &common);
    cholmod_free_dense(&e, &common);
    cholmod_finish(&common);
  }

  void BuildSystem() {
    double reference = 1.0;
    if (options.weighting == EdgeWeighting::kInverseLength) {
      std::vector<double> lengths = map.EdgeLengths();
      reference = std::max(Quantile(&lengths, 0.5), 1e-6);
    }
    diagonal.assign(static_cast<size_t>(n), options.screening);
    couplings.assign(static_cast<size_t>(n), {});
    for (const SpaceEdge& edge : map.edges()) {
      double w = 1.0;
      if (options.weighting == EdgeWeighting::kInverseLength) {
        w = reference / std::max(map.EdgeLength(edge), 1e-6);
      }
      diagonal[edge.a] += w;
      diagonal[edge.b] += w;
      couplings[edge.a].push_back({edge.b, w});
      couplings[edge.b].push_back({edge.a, w});
    }
  }

  // The system with `applied` occupied neurons as identity rows, upper triangle.
  cholmod_sparse* MaskedMatrix() {
    size_t nnz = static_cast<size_t>(n);
    for (int i = 0; i < n; ++i) nnz += couplings[i].size();
    cholmod_triplet* t = cholmod_allocate_triplet(static_cast<size_t>(n), static_cast<size_t>(n),
                                                  nnz, 1, CHOLMOD_REAL, &common);
    Require(t != nullptr, "ValueField", "CHOLMOD could not allocate the system");
    auto* ti = static_cast<int*>(t->i);
    auto* tj = static_cast<int*>(t->j);
    auto* tx = static_cast<double*>(t->x);
    size_t k = 0;
    for (int i = 0; i < n; ++i) {
      ti[k] = i;
      tj[k] = i;
      tx[k++] = applied[i] ? 1.0 : diagonal[i];
      if (applied[i]) continue;
      for (const auto& [j, w] : couplings[i]) {
        if (j > i && !applied[j]) {
          ti[k] = i;
          tj[k] = j;
          tx[k++] = -w;
        }
      }
    }
    t->nnz = k;
    cholmod_sparse* a = cholmod_triplet_to_sparse(t, k, &common);
    cholmod_free_triplet(&t, &common);
    Require(a != nullptr, "ValueField", "CHOLMOD could not assemble the system");
    return a;
  }

  void Factorise() {
    const Clock::time_point start = Clock::now();
    cholmod_free_factor(&factor, &common);
    cholmod_sparse* a = MaskedMatrix();
    if (ordering.empty()) {
      factor = cholmod_analyze(a, &common);
    } else {
      // A re-factorisation keeps the first one's fill-reducing order: the occupied rows only
      // remove entries, and ordering costs more than the numeric factorisation here.
      common.method[0].ordering = CHOLMOD_GIVEN;
      factor = cholmod_analyze_p(a, ordering.data(), nullptr, 0, &common);
      common.method[0].ordering = CHOLMOD_AMD;
    }
    const bool ok = factor != nullptr && cholmod_factorize(a, factor, &common) &&
                    common.status == CHOLMOD_OK && factor->minor == static_cast<size_t>(n);
    cholmod_free_sparse(&a, &common);
    Require(ok, "ValueField",
            "CHOLMOD could not factorise the value-field system (status " +
                std::to_string(common.status) + ")");
    const int* perm = static_cast<const int*>(factor->Perm);
    ordering.assign(perm, perm + n);
    inverse_permutation.assign(static_cast<size_t>(n), 0);
    for (int k = 0; k < n; ++k) inverse_permutation[perm[k]] = k;
    updates_since_factorisation = 0;
    ++stats.factorisations;
    stats.factorisation_time_s += Seconds(start);
  }

  bool DeleteRow(int i) {
    return cholmod_rowdel(static_cast<size_t>(inverse_permutation[i]), nullptr, factor, &common) !=
           0;
  }

  // Row i of the system as it is with the currently applied occupancy, in the factor's order.
  bool AddRow(int i) {
    size_t count = 1;
    for (const auto& c : couplings[i]) count += applied[c.first] ? 0 : 1;
    cholmod_sparse* r = cholmod_allocate_sparse(static_cast<size_t>(n), 1, count, true, true, 0,
                                                CHOLMOD_REAL, &common);
    if (r == nullptr) return false;
    auto* rp = static_cast<int*>(r->p);
    auto* ri = static_cast<int*>(r->i);
    auto* rx = static_cast<double*>(r->x);
    std::vector<std::pair<int, double>> entries;
    entries.reserve(count);
    entries.push_back({inverse_permutation[i], diagonal[i]});
    for (const auto& [j, w] : couplings[i]) {
      if (!applied[j]) entries.push_back({inverse_permutation[j], -w});
    }
    std::sort(entries.begin(), entries.end());
    rp[0] = 0;
    rp[1] = static_cast<int>(entries.size());
    for (size_t k = 0; k < entries.size(); ++k) {
      ri[k] = entries[k].first;
      rx[k] = entries[k].second;
    }
    const bool ok =
        cholmod_rowadd(static_cast<size_t>(inverse_permutation[i]), r, factor, &common) != 0;
    cholmod_free_sparse(&r, &common);
    return ok;
  }

  // Brings the factor to the occupancy `target`: deletions first, then additions, each built
  // against the occupancy applied at that moment.
  void Sync(const std::vector<char>& target) {
    int changes = 0;
    for (int i = 0; i < n; ++i) changes += target[i] != applied[i];
    if (changes == 0) return;
    if (updates_since_factorisation + changes > options.refactor_interval) {
      applied = target;
      Factorise();
      return;
    }
    const Clock::time_point start = Clock::now();
    bool ok = true;
    for (int i = 0; i < n && ok; ++i) {
      if (target[i] && !applied[i]) {
        ok = DeleteRow(i);
        if (ok) applied[i] = 1;
      }
    }
    for (int i = 0; i < n && ok; ++i) {
      if (!target[i] && applied[i]) {
        applied[i] = 0;
        ok = AddRow(i);
      }
    }
    stats.update_time_s += Seconds(start);
    stats.row_updates += changes;
    updates_since_factorisation += changes;
    if (!ok || common.status != CHOLMOD_OK) {
      // A failed modification leaves the factor undefined; start over from the matrix.
      applied = target;
      Factorise();
    }
  }

  Eigen::VectorXd SolveFor(const Eigen::VectorXd& reward) {
    auto* bx = static_cast<double*>(b->x);
    for (int i = 0; i < n; ++i) bx[i] = applied[i] ? 0.0 : reward[i];
    const Clock::time_point start = Clock::now();
    const int ok = cholmod_solve2(CHOLMOD_A, factor, b, nullptr, &x, nullptr, &y, &e, &common);
    stats.last_solve_time_s = Seconds(start);
    ++stats.solves;
    Require(ok != 0 && x != nullptr, "ValueField", "CHOLMOD solve failed");
    Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(static_cast<const double*>(x->x), n);
    for (int i = 0; i < n; ++i) {
      if (applied[i]) v[i] = 0.0;
    }
    return v;
  }
};

ValueField::ValueField(const SpaceMap& map, const ValueFieldOptions& options) {
  assert(options.IsValid(nullptr));
  Require(!map.empty(), "ValueField", "the map has no neurons");
  impl_ = std::make_unique<Impl>(map, options);
}

ValueField::~ValueField() = default;
ValueField::ValueField(ValueField&&) noexcept = default;
ValueField& ValueField::operator=(ValueField&&) noexcept = default;

const SpaceMap& ValueField::map() const { return impl_->map; }
const ValueFieldOptions& ValueField::options() const { return impl_->options; }
const ValueFieldStats& ValueField::stats() const { return impl_->stats; }

void ValueField::SetOccupied(const std::vector<int>& neurons) {
  std::fill(impl_->occupied.begin(), impl_->occupied.end(), 0);
  for (int i : neurons) Occupy(i);
}

void ValueField::Occupy(int neuron) {
  Require(neuron >= 0 && neuron < impl_->n, "ValueField",
          "neuron " + std::to_string(neuron) + " is not in the map");
  impl_->occupied[neuron] = 1;
}

void ValueField::Release(int neuron) {
  Require(neuron >= 0 && neuron < impl_->n, "ValueField",
          "neuron " + std::to_string(neuron) + " is not in the map");
  impl_->occupied[neuron] = 0;
}

bool ValueField::IsOccupied(int neuron) const { return impl_->occupied[neuron] != 0; }

int ValueField::num_occupied() const {
  int count = 0;
  for (char o : impl_->occupied) count += o;
  return count;
}

Eigen::VectorXd ValueField::Solve(const Eigen::VectorXd& reward) {
  Require(reward.size() == impl_->n, "ValueField",
          "reward has " + std::to_string(reward.size()) + " entries for " +
              std::to_string(impl_->n) + " neurons");
  Require(reward.allFinite(), "ValueField", "reward must be finite");
  impl_->Sync(impl_->occupied);
  return impl_->SolveFor(reward);
}

ViaPointPath ValueField::Climb(int start, int goal) {
  ViaPointPath path;
  Impl& m = *impl_;
  if (start < 0 || start >= m.n || goal < 0 || goal >= m.n) {
    path.status = PathStatus::kInvalidQuery;
    path.message = "start " + std::to_string(start) + " or goal " + std::to_string(goal) +
                   " is not a neuron of the map (0.." + std::to_string(m.n - 1) + ")";
    return path;
  }
  std::vector<char> target = m.occupied;
  target[start] = 0;
  target[goal] = 0;
  m.Sync(target);
  Eigen::VectorXd reward = Eigen::VectorXd::Zero(m.n);
  reward[goal] = 1.0;
  const Eigen::VectorXd v = m.SolveFor(reward);

  // Reachability is decided on the graph, not by the sign of v: across a closed wall the
  // solve leaves round-off (about 1e-17), not exact zeros.
  std::vector<char> seen(static_cast<size_t>(m.n), 0);
  std::vector<int> stack = {goal};
  seen[goal] = 1;
  while (!stack.empty() && !seen[start]) {
    const int i = stack.back();
    stack.pop_back();
    for (int j : m.map.Neighbours(i)) {
      if (!seen[j] && !target[j]) {
        seen[j] = 1;
        stack.push_back(j);
      }
    }
  }
  path.neurons.push_back(start);
  if (!seen[start]) {
    path.status = PathStatus::kUnreachable;
    path.message = "no path of free neurons joins neuron " + std::to_string(start) + " to neuron " +
                   std::to_string(goal);
  } else {
    int current = start;
    while (current != goal) {
      int next = -1;
      double best = v[current];
      for (int j : m.map.Neighbours(current)) {
        if (!target[j] && v[j] > best) {
          best = v[j];
          next = j;
        }
      }
      if (next < 0 || static_cast<int>(path.neurons.size()) > m.n) {
        // Only round-off can do this: the field has no interior maxima.
        path.status = PathStatus::kStuck;
        path.message = "the value field has no ascent at neuron " + std::to_string(current);
        break;
      }
      path.neurons.push_back(next);
      current = next;
    }
    if (current == goal) path.status = PathStatus::kReached;
  }
  path.via_points.resize(static_cast<Eigen::Index>(path.neurons.size()), 3);
  for (size_t k = 0; k < path.neurons.size(); ++k) {
    path.via_points.row(static_cast<Eigen::Index>(k)) = m.map.weights().row(path.neurons[k]);
    if (k > 0) {
      path.length +=
          (m.map.weights().row(path.neurons[k]) - m.map.weights().row(path.neurons[k - 1])).norm();
    }
  }
  return path;
}

ViaPointPath ValueField::Climb(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return Climb(impl_->map.Nearest(from), impl_->map.Nearest(to));
}

}  // namespace bodyspace::learn
