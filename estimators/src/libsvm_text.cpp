#include "libsvm_text.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace posecast {
namespace {

Status Bad(const std::string& what) {
  return InvalidArgumentError("SVM model: libsvm text: " + what);
}

// a whole token as an integer / a finite real; false when it is not one
bool ToInt(const std::string& s, int64_t* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return false;
  *out = v;
  return true;
}
bool ToReal(const std::string& s, double* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

// the most classes and support vectors a stored model may declare (before the text is seen to
// hold them): far above posecast's 200 prototypes and its training sets
constexpr int64_t kMaxClasses = 1 << 16;
constexpr int64_t kMaxSupportVectors = int64_t{1} << 31;

struct Header {
  int64_t nr_class = -1, total_sv = -1;
  std::vector<int64_t> nr_sv;
  bool svm_type = false, kernel = false, gamma = false, rho = false, label = false;
};

// reads `n` values of `key` from `in` (integers when `ints`), each checked
Status ReadValues(std::istringstream& in, const std::string& key, int64_t n, bool ints,
                  std::vector<int64_t>* out) {
  for (int64_t i = 0; i < n; ++i) {
    std::string token;
    int64_t v = 0;
    double r = 0;
    if (!(in >> token) || (ints ? !ToInt(token, &v) : !ToReal(token, &r)))
      return Bad("'" + key + "' needs " + std::to_string(n) + (ints ? " integers" : " numbers") +
                 ", value " + std::to_string(i + 1) + " is " +
                 (token.empty() ? "missing" : "'" + token + "'"));
    if (out) out->push_back(v);
  }
  return Status::Ok();
}

// the header, up to and including the "SV" keyword; *in is left after it
Status ReadHeader(std::istringstream& in, Header* h) {
  std::string key;
  auto need_counts = [&]() {
    return h->nr_class < 0 ? Bad("'" + key + "' comes before 'nr_class'") : Status::Ok();
  };
  while (in >> key) {
    if (key == "SV") return Status::Ok();
    std::string value;
    if (key == "svm_type") {
      in >> value;
      if (value != "c_svc") return Bad("'svm_type' is '" + value + "', expected c_svc");
      h->svm_type = true;
    } else if (key == "kernel_type") {
      in >> value;
      if (value != "rbf") return Bad("'kernel_type' is '" + value + "', expected rbf");
      h->kernel = true;
    } else if (key == "gamma" || key == "coef0" || key == "degree") {
      POSECAST_RETURN_IF_ERROR(ReadValues(in, key, 1, key == "degree", nullptr));
      h->gamma = h->gamma || key == "gamma";
    } else if (key == "nr_class" || key == "total_sv") {
      std::vector<int64_t> v;
      POSECAST_RETURN_IF_ERROR(ReadValues(in, key, 1, true, &v));
      const int64_t hi = key == "nr_class" ? kMaxClasses : kMaxSupportVectors;
      if (v[0] < 1 || v[0] > hi)
        return Bad("'" + key + "' is " + std::to_string(v[0]) + ", expected 1 to " +
                   std::to_string(hi));
      (key == "nr_class" ? h->nr_class : h->total_sv) = v[0];
    } else if (key == "rho" || key == "probA" || key == "probB") {
      POSECAST_RETURN_IF_ERROR(need_counts());
      POSECAST_RETURN_IF_ERROR(
          ReadValues(in, key, h->nr_class * (h->nr_class - 1) / 2, false, nullptr));
      h->rho = h->rho || key == "rho";
    } else if (key == "label") {
      POSECAST_RETURN_IF_ERROR(need_counts());
      POSECAST_RETURN_IF_ERROR(ReadValues(in, key, h->nr_class, true, nullptr));
      h->label = true;
    } else if (key == "nr_sv") {
      POSECAST_RETURN_IF_ERROR(need_counts());
      h->nr_sv.clear();
      POSECAST_RETURN_IF_ERROR(ReadValues(in, key, h->nr_class, true, &h->nr_sv));
    } else {
      return Bad("unknown header key '" + key + "'");
    }
  }
  return Bad("no 'SV' line: the support vectors are missing");
}

Status CheckHeader(const Header& h) {
  if (!h.svm_type) return Bad("no 'svm_type'");
  if (!h.kernel) return Bad("no 'kernel_type'");
  if (!h.gamma) return Bad("no 'gamma'");
  if (h.nr_class < 0) return Bad("no 'nr_class'");
  if (h.total_sv < 0) return Bad("no 'total_sv'");
  if (!h.rho) return Bad("no 'rho'");
  if (!h.label) return Bad("no 'label'");
  if (h.nr_sv.empty()) return Bad("no 'nr_sv'");
  int64_t sum = 0;
  for (size_t c = 0; c < h.nr_sv.size(); ++c) {
    if (h.nr_sv[c] < 0)
      return Bad("'nr_sv' of class " + std::to_string(c) + " is " + std::to_string(h.nr_sv[c]) +
                 ", expected a count >= 0");
    sum += h.nr_sv[c];
  }
  if (sum != h.total_sv)
    return Bad("'nr_sv' sums to " + std::to_string(sum) + ", 'total_sv' is " +
               std::to_string(h.total_sv));
  return Status::Ok();
}

// one support vector line: nr_class - 1 coefficients, then increasing index:value pairs
Status CheckSupportVector(const std::string& line, int64_t sv, int64_t coefficients,
                          int dimension) {
  std::istringstream in(line);
  const std::string where = "support vector " + std::to_string(sv + 1) + ": ";
  std::string token;
  for (int64_t k = 0; k < coefficients; ++k) {
    double v = 0;
    if (!(in >> token) || !ToReal(token, &v))
      return Bad(where + "expected " + std::to_string(coefficients) + " coefficients");
  }
  int64_t last = 0;
  while (in >> token) {
    const size_t colon = token.find(':');
    int64_t index = 0;
    double value = 0;
    if (colon == std::string::npos || !ToInt(token.substr(0, colon), &index) ||
        !ToReal(token.substr(colon + 1), &value))
      return Bad(where + "'" + token + "' is not index:value");
    if (index <= last || index > dimension)
      return Bad(where + "index " + std::to_string(index) + " must be in (" + std::to_string(last) +
                 ", " + std::to_string(dimension) + "]");
    last = index;
  }
  return Status::Ok();
}

}  // namespace

Status CheckLibsvmModelText(const std::string& text, int dimension, size_t max_classes) {
  std::istringstream in(text);
  Header h;
  POSECAST_RETURN_IF_ERROR(ReadHeader(in, &h));
  POSECAST_RETURN_IF_ERROR(CheckHeader(h));
  if (static_cast<uint64_t>(h.nr_class) > max_classes)
    return Bad("'nr_class' is " + std::to_string(h.nr_class) + ", more than the " +
               std::to_string(max_classes) + " prototypes stored");
  // libsvm skips the rest of the "SV" line, then reads one line per support vector
  std::string line;
  std::getline(in, line);
  int64_t sv = 0;
  while (std::getline(in, line)) {
    // libsvm takes the next total_sv lines as they come, an empty one too: only the lines after
    // the last support vector may be empty
    if (line.find_first_not_of(" \t\r") == std::string::npos) {
      if (sv < h.total_sv)
        return Bad("support vector " + std::to_string(sv + 1) + ": the line is empty");
      continue;
    }
    if (sv == h.total_sv)
      return Bad("more support vector lines than the " + std::to_string(h.total_sv) +
                 " 'total_sv' announces");
    POSECAST_RETURN_IF_ERROR(CheckSupportVector(line, sv, h.nr_class - 1, dimension));
    ++sv;
  }
  if (sv != h.total_sv)
    return Bad(std::to_string(sv) + " support vector lines, 'total_sv' is " +
               std::to_string(h.total_sv));
  return Status::Ok();
}

}  // namespace posecast
