// Checked reads of the YAML nodes of a scenario: each names the node's line, column and key
// path when the node is not what the schema expects.
#include "scenario_parser.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include "posecast/core/data_paths.h"
#include "posecast/core/message_text.h"

namespace posecast::scenario_parsing {

namespace fs = std::filesystem;

const char* TypeName(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "nothing (null)";
    case YAML::NodeType::Scalar: return "a scalar";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a map";
    default: return "an undefined node";
  }
}

Status Parser::Error(const YAML::Node& at, const std::string& key, const std::string& what) const {
  const YAML::Mark m = at.Mark();
  std::ostringstream os;
  os << source_;
  if (!m.is_null()) os << ":" << m.line + 1 << ":" << m.column + 1;
  // the key as the file spells it, control characters escaped
  os << ": " << QuoteForMessage(key) << " " << what;
  return InvalidArgumentError(os.str());
}

// unknown and repeated keys of a map, in the order written
Status Parser::CheckKeys(const YAML::Node& map, const std::string& path,
                         const std::vector<std::string>& allowed) const {
  std::set<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string("?");
    const std::string full = path.empty() ? key : path + "." + key;
    if (!it->first.IsScalar()) return Error(it->first, full, "is not a valid key");
    bool known = false;
    for (const auto& a : allowed) known = known || a == key;
    if (!known) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      return Error(it->first, full,
                   "is not a known key" + std::string(path.empty() ? "" : " of '" + path + "'") +
                       " (expected one of: " + list + ")");
    }
    if (!seen.insert(key).second) return Error(it->first, full, "appears more than once");
  }
  return Status::Ok();
}

Status Parser::RequireMap(const YAML::Node& n, const std::string& key) const {
  if (!n.IsMap()) return Error(n, key, std::string("must be a map, got ") + TypeName(n));
  return Status::Ok();
}

// a non-empty list; an optional one may be omitted instead
Status Parser::RequireList(const YAML::Node& n, const std::string& key, bool optional) const {
  if (!n.IsSequence()) return Error(n, key, std::string("must be a list, got ") + TypeName(n));
  if (n.size() == 0) {
    return Error(n, key,
                 optional ? "must not be an empty list (omit the key for none)"
                          : "must list at least one entry, got an empty list");
  }
  return Status::Ok();
}

// the value of a required key, or an error at the map
StatusOr<YAML::Node> Parser::Required(const YAML::Node& map, const std::string& path,
                                      const std::string& key) const {
  YAML::Node n = map[key];
  if (!n.IsDefined()) {
    return Error(map, Join(path, key),
                 "is required" + std::string(path.empty() ? "" : " in '" + path + "'"));
  }
  return n;
}

std::string Parser::Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

StatusOr<std::string> Parser::String(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar()) return Error(n, key, std::string("must be a string, got ") + TypeName(n));
  return n.Scalar();
}

StatusOr<std::string> Parser::Identifier(const YAML::Node& n, const std::string& key) const {
  POSECAST_ASSIGN_OR_RETURN(std::string s, String(n, key));
  bool ok = !s.empty();
  for (char c : s)
    ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.');
  if (!ok)
    return Error(n, key, "must be a name of letters, digits, '_', '-' or '.', got '" + s + "'");
  return s;
}

StatusOr<double> Parser::Number(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar()) return Error(n, key, std::string("must be a number, got ") + TypeName(n));
  const std::string& s = n.Scalar();
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) {
    return Error(n, key, "must be a finite number, got '" + s + "'");
  }
  return v;
}

// a number in [lo, hi] (open ends when the flags say so)
StatusOr<double> Parser::NumberIn(const YAML::Node& n, const std::string& key, double lo, double hi,
                                  bool lo_open, bool hi_open, const std::string& unit) const {
  POSECAST_ASSIGN_OR_RETURN(double v, Number(n, key));
  const bool ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    std::ostringstream os;
    os << "must be in " << (lo_open ? "(" : "[") << lo << ", ";
    if (std::isinf(hi))
      os << "inf)";
    else
      os << hi << (hi_open ? ")" : "]");
    if (!unit.empty()) os << " " << unit;
    os << ", got " << n.Scalar();
    return Error(n, key, os.str());
  }
  return v;
}

StatusOr<uint64_t> Parser::Unsigned(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar()) return Error(n, key, std::string("must be an integer, got ") + TypeName(n));
  const std::string& s = n.Scalar();
  bool digits = !s.empty() && s.size() <= 20;
  for (char c : s) digits = digits && c >= '0' && c <= '9';
  errno = 0;
  const unsigned long long v = digits ? std::strtoull(s.c_str(), nullptr, 10) : 0;
  if (!digits || errno == ERANGE) {
    return Error(n, key, "must be an integer in [0, 2^64 - 1], got '" + s + "'");
  }
  return static_cast<uint64_t>(v);
}

StatusOr<int64_t> Parser::Integer(const YAML::Node& n, const std::string& key, int64_t lo,
                                  int64_t hi) const {
  if (!n.IsScalar()) return Error(n, key, std::string("must be an integer, got ") + TypeName(n));
  const std::string& s = n.Scalar();
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE) {
    return Error(n, key, "must be an integer, got '" + s + "'");
  }
  if (v < lo || v > hi) {
    return Error(n, key,
                 "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + s);
  }
  return static_cast<int64_t>(v);
}

std::optional<bool> Parser::BoolText(const std::string& s) {
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  return std::nullopt;
}

StatusOr<bool> Parser::Bool(const YAML::Node& n, const std::string& key) const {
  if (n.IsScalar()) {
    if (auto b = BoolText(n.Scalar())) return *b;
  }
  return Error(n, key,
               "must be true or false, got " +
                   (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string(TypeName(n))));
}

StatusOr<Eigen::Vector3d> Parser::Vector(const YAML::Node& n, const std::string& key,
                                         int size) const {
  if (!n.IsSequence() || static_cast<int>(n.size()) != size) {
    return Error(
        n, key,
        "must be a list of " + std::to_string(size) + " numbers, got " +
            (n.IsSequence() ? std::to_string(n.size()) + " items" : std::string(TypeName(n))));
  }
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int i = 0; i < size; ++i) {
    POSECAST_ASSIGN_OR_RETURN(v[i], Number(n[i], key + "[" + std::to_string(i) + "]"));
  }
  return v;
}

StatusOr<ScenarioValue> Parser::Scalar(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar()) return Error(n, key, std::string("must be a scalar, got ") + TypeName(n));
  const YAML::Mark m = n.Mark();
  return ScenarioValue{n.Scalar(), m.line + 1, m.column + 1, ""};
}

// resolves a path against the scenario's folder, then each folder of the data search path
StatusOr<std::string> Parser::Path(const YAML::Node& n, const std::string& key) const {
  POSECAST_ASSIGN_OR_RETURN(std::string s, String(n, key));
  if (s.empty()) return Error(n, key, "must be a file path, got an empty string");
  std::vector<std::string> tried;
  if (fs::path(s).is_absolute()) {
    tried.push_back(s);
  } else {
    if (!options_.base_dir.empty()) tried.push_back((fs::path(options_.base_dir) / s).string());
    for (std::string& c : DataCandidates(s)) tried.push_back(std::move(c));
  }
  if (!options_.check_files_exist) return tried.front();
  for (const auto& t : tried) {
    std::error_code ec;
    if (fs::is_regular_file(t, ec)) return t;
  }
  std::string list;
  for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t;
  return Error(n, key, "names a file that does not exist (tried " + list + ")");
}

}  // namespace posecast::scenario_parsing
