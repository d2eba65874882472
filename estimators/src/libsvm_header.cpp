#include "libsvm_header.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "posecast/core/message_text.h"

namespace posecast {
namespace {

bool IsNumber(const std::string& s) {
  errno = 0;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && errno != ERANGE;
}

bool IsInt(const std::string& s, long lo, long hi, long* out) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || v < lo || v > hi) return false;
  if (out) *out = v;
  return true;
}

bool OneOf(const std::string& s, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (s == n) return true;
  return false;
}

}  // namespace

Status CheckLibsvmHeader(std::string_view text) {
  // libsvm reads its lines with fgets() and strlen(): a NUL byte ends a line early and makes its
  // reader see fewer values than posecast's checks saw (it then passes NULL to strtod)
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') {
      const size_t line = 1 + static_cast<size_t>(std::count(text.begin(), text.begin() + i, '\n'));
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", c);
      return InvalidArgumentError("SVM model: libsvm text line " + std::to_string(line) +
                                  ": holds the control byte " + hex + ", expected plain text");
    }
  }
  std::istringstream lines{std::string(text)};
  std::string line;
  long nr_class = -1;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string t; words >> t;) w.push_back(t);
    if (w.empty()) continue;
    const std::string& key = w[0];
    const size_t values = w.size() - 1;
    auto bad = [&](const std::string& what) {
      return InvalidArgumentError("SVM model: libsvm text line " + std::to_string(number) + ": " +
                                  QuoteForMessage(key) + " " + what);
    };
    if (key == "SV") {
      if (values != 0) return bad("must stand alone on its line");
      return Status::Ok();
    }
    const long pairs = nr_class > 0 ? nr_class * (nr_class - 1) / 2 : 0;
    if (key == "svm_type") {
      if (values != 1 || !OneOf(w[1], {"c_svc", "nu_svc", "one_class", "epsilon_svr", "nu_svr"}))
        return bad("must be one of c_svc, nu_svc, one_class, epsilon_svr, nu_svr");
    } else if (key == "kernel_type") {
      if (values != 1 || !OneOf(w[1], {"linear", "polynomial", "rbf", "sigmoid", "precomputed"}))
        return bad("must be one of linear, polynomial, rbf, sigmoid, precomputed");
    } else if (key == "degree") {
      if (values != 1 || !IsInt(w[1], -100000, 100000, nullptr)) return bad("must be an integer");
    } else if (key == "gamma" || key == "coef0") {
      if (values != 1 || !IsNumber(w[1])) return bad("must be one number");
    } else if (key == "nr_class") {
      if (values != 1 || !IsInt(w[1], 1, 65535, &nr_class))
        return bad("must be an integer in [1, 65535]");
    } else if (key == "total_sv") {
      if (values != 1 || !IsInt(w[1], 0, 0x7fffffffL, nullptr))
        return bad("must be a non-negative integer");
    } else if (OneOf(key, {"rho", "probA", "probB", "label", "nr_sv"})) {
      if (nr_class < 0) return bad("comes before 'nr_class', on which its length depends");
      const bool per_class = key == "label" || key == "nr_sv";
      const long expected = per_class ? nr_class : pairs;
      if (static_cast<long>(values) != expected)
        return bad("must hold " + std::to_string(expected) + " values (nr_class " +
                   std::to_string(nr_class) + "), found " + std::to_string(values));
      for (size_t i = 1; i < w.size(); ++i) {
        const bool ok = per_class
                            ? IsInt(w[i], key == "nr_sv" ? 0 : -0x7fffffffL, 0x7fffffffL, nullptr)
                            : IsNumber(w[i]);
        if (!ok)
          return bad("holds " + QuoteForMessage(w[i]) + ", " +
                     (key == "nr_sv" ? "expected a count >= 0"
                      : per_class    ? "expected an integer"
                                     : "not a number"));
      }
    } else {
      return bad("is not a key of a libsvm model");
    }
  }
  return InvalidArgumentError("SVM model: the libsvm text has no 'SV' line");
}

}  // namespace posecast
