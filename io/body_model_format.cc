#include "io/body_model_format.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"

namespace bodyspace::io {

namespace {

// Reads the format line by line, skipping blank and comment lines; every failure names the
// source and line.
class LineReader {
 public:
  LineReader(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}

  // The next record's tokens; an empty vector at the end of the input.
  std::vector<std::string> Next() {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::istringstream tokens(line);
      std::vector<std::string> out;
      std::string token;
      while (tokens >> token) out.push_back(token);
      if (out.empty() || out[0][0] == '#') continue;
      return out;
    }
    ++line_;
    return {};
  }

  // The next record, which must start with `keyword`.
  std::vector<std::string> Expect(const std::string& keyword) {
    std::vector<std::string> r = Next();
    if (r.empty()) Fail(keyword, "missing (the file ends early)");
    if (r[0] != keyword) Fail(keyword, "expected '" + keyword + "', found '" + r[0] + "'");
    return r;
  }

  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw Error(source_ + ":" + std::to_string(line_) + ": " + field + ": " + what);
  }

  double Number(const std::string& token, const std::string& field) const {
    double v = 0;
    const char* first = token.data();
    const char* last = first + token.size();
    auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec != std::errc() || ptr != last) Fail(field, "'" + token + "' is not a number");
    if (!std::isfinite(v)) Fail(field, "value '" + token + "' is not finite");
    return v;
  }

  int Count(const std::string& token, const std::string& field) const {
    int v = 0;
    auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
    if (ec != std::errc() || ptr != token.data() + token.size() || v < 1 || v > 100000) {
      Fail(field, "'" + token + "' is not a count in 1..100000");
    }
    return v;
  }

  // A record `keyword v1 .. vn` with exactly n numbers.
  Eigen::VectorXd Vector(const std::string& keyword, int n) {
    std::vector<std::string> r = Expect(keyword);
    if (static_cast<int>(r.size()) - 1 != n) {
      Fail(keyword,
           "expected " + std::to_string(n) + " numbers, got " + std::to_string(r.size() - 1));
    }
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v(i) = Number(r[i + 1], keyword + "[" + std::to_string(i) + "]");
    return v;
  }

  // `keyword n name1 .. namen`
  std::vector<std::string> Names(const std::string& keyword) {
    std::vector<std::string> r = Expect(keyword);
    if (r.size() < 2) Fail(keyword, "missing count");
    const int n = Count(r[1], keyword);
    if (static_cast<int>(r.size()) - 2 != n) {
      Fail(keyword,
           "expected " + std::to_string(n) + " names, got " + std::to_string(r.size() - 2));
    }
    return {r.begin() + 2, r.end()};
  }

  int line() const { return line_; }

 private:
  std::istream& in_;
  std::string source_;
  int line_ = 0;
};

std::string Format(double v) {
  char buffer[64];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), v);
  return std::string(buffer, ptr);
}

void WriteVector(std::ostream& out, const std::string& keyword, const Eigen::VectorXd& v) {
  out << keyword;
  for (Eigen::Index i = 0; i < v.size(); ++i) out << ' ' << Format(v(i));
  out << '\n';
}

}  // namespace

void ValidateBodyModel(const BodyModelData& m, const std::string& source) {
  auto fail = [&](const std::string& field, const std::string& what) {
    throw Error(source + ": " + field + ": " + what);
  };
  const Eigen::Index in = static_cast<Eigen::Index>(m.input_names.size());
  const Eigen::Index out = static_cast<Eigen::Index>(m.output_names.size());
  if (in < 1) fail("inputs", "no inputs");
  if (out < 1) fail("outputs", "no outputs");
  auto check_names = [&](const std::string& field, const std::vector<std::string>& names) {
    for (size_t i = 0; i < names.size(); ++i) {
      const std::string& name = names[i];
      if (name.empty() || name.find_first_of(" \t\r\n#") != std::string::npos) {
        fail(field, "name " + std::to_string(i + 1) + " '" + name +
                        "' must be non-empty without blanks or '#'");
      }
      for (size_t k = 0; k < i; ++k) {
        if (names[k] == name) fail(field, "name '" + name + "' appears twice");
      }
    }
  };
  check_names("inputs", m.input_names);
  check_names("outputs", m.output_names);
  if (m.arm.find_first_of(" \t\r\n#") != std::string::npos) {
    fail("arm", "'" + m.arm + "' must not contain blanks or '#'");
  }
  auto check_vector = [&](const std::string& field, const Eigen::VectorXd& v, Eigen::Index n,
                          bool positive) {
    if (v.size() != n) {
      fail(field, "has " + std::to_string(v.size()) + " values, expected " + std::to_string(n));
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!std::isfinite(v(i))) fail(field, "value " + std::to_string(i) + " is not finite");
      if (positive && !(v(i) > 0)) {
        fail(field, "value " + std::to_string(i) + " = " + Format(v(i)) + " must be > 0");
      }
    }
  };
  check_vector("input_offset", m.input_offset, in, false);
  check_vector("input_scale", m.input_scale, in, true);
  check_vector("output_offset", m.output_offset, out, false);
  check_vector("output_scale", m.output_scale, out, true);
  check_vector("domain_lower", m.domain_lower, in, false);
  check_vector("domain_upper", m.domain_upper, in, false);
  for (Eigen::Index i = 0; i < in; ++i) {
    if (m.domain_lower(i) > m.domain_upper(i)) {
      fail("domain_lower", "joint " + std::to_string(i + 1) + ": lower " +
                               Format(m.domain_lower(i)) + " > upper " + Format(m.domain_upper(i)));
    }
  }
  if (m.layers.empty()) fail("layers", "no layers");
  Eigen::Index fan_in = in;
  for (size_t l = 0; l < m.layers.size(); ++l) {
    const BodyModelLayer& layer = m.layers[l];
    const std::string field = "layer " + std::to_string(l + 1);
    const bool last = l + 1 == m.layers.size();
    const std::string expected = last ? "linear" : "tanh";
    if (layer.activation != expected) {
      fail(field, "activation '" + layer.activation + "', expected '" + expected + "'");
    }
    if (layer.weights.cols() != fan_in) {
      fail(field, "weights have " + std::to_string(layer.weights.cols()) + " columns, expected " +
                      std::to_string(fan_in) + " (the previous layer's units)");
    }
    if (last && layer.weights.rows() != out) {
      fail(field, "has " + std::to_string(layer.weights.rows()) + " units, expected " +
                      std::to_string(out) + " outputs");
    }
    if (layer.biases.size() != layer.weights.rows()) {
      fail(field, "has " + std::to_string(layer.biases.size()) + " biases for " +
                      std::to_string(layer.weights.rows()) + " units");
    }
    if (!layer.weights.allFinite()) fail(field, "weights are not all finite");
    if (!layer.biases.allFinite()) fail(field, "biases are not all finite");
    fan_in = layer.weights.rows();
  }
}

BodyModelData ReadBodyModel(std::istream& in, const std::string& source) {
  LineReader r(in, source);
  BodyModelData m;
  std::vector<std::string> tag = r.Next();
  if (tag.empty()) r.Fail("format", "empty file, expected '" + std::string(kBodyModelFormat) + "'");
  if (tag.size() != 1 || tag[0] != kBodyModelFormat) {
    r.Fail("format", "tag '" + tag[0] + "', expected '" + kBodyModelFormat + "'");
  }
  std::vector<std::string> arm = r.Expect("arm");
  if (arm.size() > 2) r.Fail("arm", "expected one name");
  if (arm.size() == 2) m.arm = arm[1];
  m.input_names = r.Names("inputs");
  m.output_names = r.Names("outputs");
  const int n_in = static_cast<int>(m.input_names.size());
  const int n_out = static_cast<int>(m.output_names.size());
  m.input_offset = r.Vector("input_offset", n_in);
  m.input_scale = r.Vector("input_scale", n_in);
  m.output_offset = r.Vector("output_offset", n_out);
  m.output_scale = r.Vector("output_scale", n_out);
  m.domain_lower = r.Vector("domain_lower", n_in);
  m.domain_upper = r.Vector("domain_upper", n_in);
  std::vector<std::string> layers = r.Expect("layers");
  if (layers.size() != 2) r.Fail("layers", "expected one count");
  const int n_layers = r.Count(layers[1], "layers");
  int previous_units = n_in;
  for (int l = 0; l < n_layers; ++l) {
    const std::string field = "layer " + std::to_string(l + 1);
    std::vector<std::string> head = r.Expect("layer");
    if (head.size() != 5) r.Fail(field, "expected 'layer <index> <activation> <units> <inputs>'");
    if (head[1] != std::to_string(l + 1)) {
      r.Fail(field, "index '" + head[1] + "', expected " + std::to_string(l + 1));
    }
    BodyModelLayer layer;
    layer.activation = head[2];
    const int units = r.Count(head[3], field + " units");
    const int fan_in = r.Count(head[4], field + " inputs");
    // Checked before anything is allocated: the counts come from the file, and units x inputs
    // of two plausible counts is tens of gigabytes.
    if (fan_in != previous_units) {
      r.Fail(field, std::to_string(fan_in) + " inputs, expected " + std::to_string(previous_units) +
                        (l == 0 ? " (the model's inputs)" : " (the previous layer's units)"));
    }
    previous_units = units;
    // Grown row by row as the rows are read, so memory follows the file's size, not its counts.
    std::vector<double> weights;
    for (int j = 0; j < units; ++j) {
      std::vector<std::string> row = r.Next();
      const std::string row_field = field + " weights row " + std::to_string(j + 1);
      if (row.empty()) r.Fail(row_field, "missing (the file ends early)");
      if (static_cast<int>(row.size()) != fan_in) {
        r.Fail(row_field, "expected " + std::to_string(fan_in) + " numbers, got " +
                              std::to_string(row.size()));
      }
      for (int i = 0; i < fan_in; ++i) weights.push_back(r.Number(row[i], row_field));
    }
    layer.weights =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            weights.data(), units, fan_in);
    std::vector<std::string> b = r.Expect("biases");
    if (b.size() < 2 || r.Count(b[1], field + " biases") != units ||
        static_cast<int>(b.size()) != units + 2) {
      r.Fail(field + " biases", "expected 'biases " + std::to_string(units) + "' and " +
                                    std::to_string(units) + " numbers");
    }
    layer.biases.resize(units);
    for (int j = 0; j < units; ++j) layer.biases(j) = r.Number(b[j + 2], field + " biases");
    m.layers.push_back(std::move(layer));
  }
  std::vector<std::string> end = r.Expect("end");
  if (end.size() != 1) r.Fail("end", "unexpected tokens after 'end'");
  if (!r.Next().empty()) r.Fail("end", "content after 'end'");
  ValidateBodyModel(m, source);
  return m;
}

BodyModelData ReadBodyModel(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the body model file");
  return ReadBodyModel(in, path);
}

void WriteBodyModel(std::ostream& out, const BodyModelData& m) {
  ValidateBodyModel(m, "body model to write");
  out << kBodyModelFormat << '\n'
      << "# Feed-forward body model (Bhat & Mohan 2018, eq. 1): tanh hidden layers, linear\n"
      << "# output. The net sees x = (q - input_offset) / input_scale (q in rad) and the model\n"
      << "# gives s = output_offset + output_scale * y (m, world frame). Each layer: its weight\n"
      << "# matrix (units x inputs, one row per line), then its biases.\n"
      << "arm" << (m.arm.empty() ? "" : " " + m.arm) << '\n';
  out << "inputs " << m.input_names.size();
  for (const std::string& n : m.input_names) out << ' ' << n;
  out << "\noutputs " << m.output_names.size();
  for (const std::string& n : m.output_names) out << ' ' << n;
  out << '\n';
  WriteVector(out, "input_offset", m.input_offset);
  WriteVector(out, "input_scale", m.input_scale);
  WriteVector(out, "output_offset", m.output_offset);
  WriteVector(out, "output_scale", m.output_scale);
  WriteVector(out, "domain_lower", m.domain_lower);
  WriteVector(out, "domain_upper", m.domain_upper);
  out << "layers " << m.layers.size() << '\n';
  for (size_t l = 0; l < m.layers.size(); ++l) {
    const BodyModelLayer& layer = m.layers[l];
    out << "layer " << l + 1 << ' ' << layer.activation << ' ' << layer.weights.rows() << ' '
        << layer.weights.cols() << '\n';
    for (Eigen::Index j = 0; j < layer.weights.rows(); ++j) {
      for (Eigen::Index i = 0; i < layer.weights.cols(); ++i) {
        out << (i ? " " : "") << Format(layer.weights(j, i));
      }
      out << '\n';
    }
    out << "biases " << layer.biases.size();
    for (Eigen::Index j = 0; j < layer.biases.size(); ++j) out << ' ' << Format(layer.biases(j));
    out << '\n';
  }
  out << "end\n";
}

void WriteBodyModel(const std::string& path, const BodyModelData& m) {
  WriteFileAtomic(path, [&](std::ostream& out) { WriteBodyModel(out, m); });
}

}  // namespace bodyspace::io
