// The last line every posecast benchmark prints: one JSON object with its figures, so that a
// script reads them without parsing the tables above it, e.g.
//   {"bench":"knn","n":[1024,4096],"batched_1thr_ms_per_query":[0.41,1.52],...}
// Non-finite numbers become null. Keys are plain ASCII identifiers.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace posecast::bench {

class JsonLine {
 public:
  explicit JsonLine(const std::string& bench) { Add("bench", bench); }

  JsonLine& Add(const std::string& key, double value) { return Raw(key, Number(value)); }
  JsonLine& Add(const std::string& key, int value) { return Raw(key, std::to_string(value)); }
  JsonLine& Add(const std::string& key, bool value) { return Raw(key, value ? "true" : "false"); }
  JsonLine& Add(const std::string& key, const char* value) { return Add(key, std::string(value)); }
  JsonLine& Add(const std::string& key, const std::string& value) {
    std::string quoted = "\"";
    for (char c : value) {
      if (c == '"' || c == '\\') quoted += '\\';
      if (static_cast<unsigned char>(c) >= 0x20) quoted += c;
    }
    return Raw(key, quoted + "\"");
  }
  JsonLine& Add(const std::string& key, const std::vector<double>& values) {
    std::string list = "[";
    for (size_t i = 0; i < values.size(); ++i) list += (i ? "," : "") + Number(values[i]);
    return Raw(key, list + "]");
  }

  /// Prints the object and a newline on stdout.
  void Print() const { std::printf("{%s}\n", body_.c_str()); }

 private:
  static std::string Number(double v) {
    if (!std::isfinite(v)) return "null";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
  }
  JsonLine& Raw(const std::string& key, const std::string& value) {
    body_ += (body_.empty() ? "\"" : ",\"") + key + "\":" + value;
    return *this;
  }
  std::string body_;
};

}  // namespace posecast::bench
