// BVH text to a BvhClip: the tokenizer and the parser, whose errors name file and line.
#include "posecast/bodies/bvh.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <unordered_map>
#include <utility>

namespace posecast {
namespace {

constexpr int kMaxJoints = 10000;
constexpr int64_t kMaxFrames = 10'000'000;
constexpr int64_t kMaxFileBytes = int64_t{1} << 30;

// one whitespace-separated word of the file; braces are always words of their own
struct Token {
  std::string_view text;
  int line = 0;
  bool end() const { return text.empty(); }
};

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {}

  // the next word, or an empty one (on the last line) at the end of the text
  Token Next() {
    SkipSpace();
    Token t;
    t.line = line_;
    if (pos_ >= text_.size()) return t;
    size_t start = pos_;
    if (text_[pos_] == '{' || text_[pos_] == '}') {
      ++pos_;
    } else {
      while (pos_ < text_.size() && !IsSpace(text_[pos_]) && text_[pos_] != '{' &&
             text_[pos_] != '}') {
        ++pos_;
      }
    }
    t.text = text_.substr(start, pos_ - start);
    return t;
  }
  Token Peek() const {
    Lexer copy = *this;
    return copy.Next();
  }
  size_t remaining() const { return text_.size() - std::min(pos_, text_.size()); }

 private:
  void SkipSpace() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) {
      // "\n", "\r\n" and a lone "\r" each end one line
      if (text_[pos_] == '\n' ||
          (text_[pos_] == '\r' && (pos_ + 1 >= text_.size() || text_[pos_ + 1] != '\n'))) {
        ++line_;
      }
      ++pos_;
    }
  }

  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
};

// a word as it may appear in a message: printable, and not too long
std::string Quote(const Token& t) {
  if (t.end()) return "end of file";
  std::string s = "'";
  for (size_t i = 0; i < t.text.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(t.text[i]);
    s += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (t.text.size() > 40) s += "...";
  return s + "'";
}

bool EqualsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const char x = (a[i] >= 'A' && a[i] <= 'Z') ? a[i] - 'A' + 'a' : a[i];
    const char y = (b[i] >= 'A' && b[i] <= 'Z') ? b[i] - 'A' + 'a' : b[i];
    if (x != y) return false;
  }
  return true;
}

enum class NumberKind { kFinite, kNotFinite, kNotANumber };

NumberKind ParseNumber(std::string_view t, double* out) {
  const char* b = t.data();
  const char* e = b + t.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && *b == '-') return NumberKind::kNotANumber;
  }
  if (b == e) return NumberKind::kNotANumber;
  const auto [p, ec] = std::from_chars(b, e, *out);
  if (p != e) return NumberKind::kNotANumber;
  if (ec == std::errc::result_out_of_range) return NumberKind::kNotFinite;
  if (ec != std::errc()) return NumberKind::kNotANumber;
  return std::isfinite(*out) ? NumberKind::kFinite : NumberKind::kNotFinite;
}

bool ParseInteger(std::string_view t, int64_t* out) {
  const char* b = t.data();
  const char* e = b + t.size();
  if (b != e && *b == '+') ++b;
  const auto [p, ec] = std::from_chars(b, e, *out);
  return b != e && p == e && ec == std::errc();
}

bool ParseChannel(std::string_view t, BvhChannel* out) {
  static constexpr std::pair<std::string_view, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::kXposition}, {"Yposition", BvhChannel::kYposition},
      {"Zposition", BvhChannel::kZposition}, {"Xrotation", BvhChannel::kXrotation},
      {"Yrotation", BvhChannel::kYrotation}, {"Zrotation", BvhChannel::kZrotation}};
  for (const auto& [name, channel] : kNames) {
    if (EqualsNoCase(t, name)) {
      *out = channel;
      return true;
    }
  }
  return false;
}

// an open JOINT/ROOT block while parsing the hierarchy
struct OpenJoint {
  int index = 0;
  bool has_offset = false;
  bool has_channels = false;
};

class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : lex_(text), source_(source) {}

  StatusOr<BvhClip> Run() {
    BvhClip clip;
    clip.source = source_;
    POSECAST_RETURN_IF_ERROR(ParseHierarchy(&clip));
    POSECAST_RETURN_IF_ERROR(ParseMotion(&clip));
    return clip;
  }
  // line of the frame count, for messages about it after parsing
  int frames_line() const { return frames_line_; }

 private:
  Status Error(int line, const std::string& what) const {
    return InvalidArgumentError(source_ + ":" + std::to_string(line) + ": " + what);
  }

  std::string JointLabel(const BvhClip& clip, int j) const {
    return "'" + clip.joints[j].name + "' (line " + std::to_string(clip.joints[j].line) + ")";
  }

  Status ReadNumber(const std::string& what, double* out) {
    const Token t = lex_.Next();
    switch (ParseNumber(t.text, out)) {
      case NumberKind::kFinite: return Status::Ok();
      case NumberKind::kNotFinite:
        return Error(t.line, "expected a finite number as " + what + ", found " + Quote(t));
      case NumberKind::kNotANumber: break;
    }
    return Error(t.line, "expected a number as " + what + ", found " + Quote(t));
  }

  Status ReadOffset(const std::string& owner, Eigen::Vector3d* offset) {
    for (int k = 0; k < 3; ++k) {
      POSECAST_RETURN_IF_ERROR(ReadNumber(
          std::string("the ") + "XYZ"[k] + " component of the OFFSET of " + owner, &(*offset)[k]));
    }
    return Status::Ok();
  }

  Status ExpectWord(std::string_view word, const std::string& context) {
    const Token t = lex_.Next();
    if (!EqualsNoCase(t.text, word)) {
      return Error(t.line,
                   "expected '" + std::string(word) + "' " + context + ", found " + Quote(t));
    }
    return Status::Ok();
  }

  // "ROOT name {" or "JOINT name {": the name is the rest of the keyword's line
  Status OpenJointBlock(const Token& keyword, int parent, BvhClip* clip,
                        std::vector<OpenJoint>* open, std::unordered_map<std::string, int>* names) {
    if (static_cast<int>(clip->joints.size()) >= kMaxJoints) {
      return Error(keyword.line,
                   "expected at most " + std::to_string(kMaxJoints) + " joints in the hierarchy");
    }
    std::string name;
    while (true) {
      const Token t = lex_.Peek();
      if (t.end() || t.line != keyword.line || t.text == "{" || t.text == "}") break;
      lex_.Next();
      if (!name.empty()) name += ' ';
      name.append(t.text);
    }
    const std::string kw(keyword.text);
    if (name.empty()) return Error(keyword.line, "expected a joint name after '" + kw + "'");
    const auto [it, inserted] = names->emplace(name, static_cast<int>(clip->joints.size()));
    if (!inserted) {
      return Error(keyword.line, "expected unique joint names, but '" + name +
                                     "' is already the name of the joint at line " +
                                     std::to_string(clip->joints[it->second].line));
    }
    POSECAST_RETURN_IF_ERROR(ExpectWord("{", "after '" + kw + " " + name + "'"));
    BvhJoint joint;
    joint.name = name;
    joint.parent = parent;
    joint.line = keyword.line;
    clip->joints.push_back(std::move(joint));
    open->push_back({static_cast<int>(clip->joints.size()) - 1, false, false});
    return Status::Ok();
  }

  Status ReadChannels(const Token& keyword, BvhJoint* joint) {
    const Token count_token = lex_.Next();
    int64_t count = 0;
    if (!ParseInteger(count_token.text, &count) || count < 1 || count > 6) {
      return Error(count_token.line,
                   "expected a channel count from 1 to 6 after CHANNELS of joint '" + joint->name +
                       "', found " + Quote(count_token));
    }
    for (int64_t k = 0; k < count; ++k) {
      const Token t = lex_.Peek();
      BvhChannel channel;
      if (!ParseChannel(t.text, &channel)) {
        return Error(keyword.line, "expected " + std::to_string(count) +
                                       " channel names (Xposition ... Zrotation) after "
                                       "'CHANNELS " +
                                       std::to_string(count) + "' of joint '" + joint->name +
                                       "', found " + std::to_string(k) + " and then " + Quote(t) +
                                       " on line " + std::to_string(t.line));
      }
      lex_.Next();
      if (std::find(joint->channels.begin(), joint->channels.end(), channel) !=
          joint->channels.end()) {
        return Error(t.line, "expected each channel once in joint '" + joint->name + "', found " +
                                 Quote(t) + " twice");
      }
      joint->channels.push_back(channel);
    }
    return Status::Ok();
  }

  Status ReadEndSite(const Token& keyword, BvhJoint* joint) {
    POSECAST_RETURN_IF_ERROR(ExpectWord("Site", "after 'End' in joint '" + joint->name + "'"));
    if (joint->has_end_site) {
      return Error(keyword.line, "expected at most one End Site in joint '" + joint->name + "'");
    }
    POSECAST_RETURN_IF_ERROR(ExpectWord("{", "after 'End Site'"));
    POSECAST_RETURN_IF_ERROR(
        ExpectWord("OFFSET", "in the End Site of joint '" + joint->name + "'"));
    POSECAST_RETURN_IF_ERROR(
        ReadOffset("the End Site of joint '" + joint->name + "'", &joint->end_site));
    POSECAST_RETURN_IF_ERROR(
        ExpectWord("}", "closing the End Site of joint '" + joint->name + "'"));
    joint->has_end_site = true;
    return Status::Ok();
  }

  // one word inside the innermost open joint block
  Status JointBodyItem(const Token& t, BvhClip* clip, std::vector<OpenJoint>* open,
                       std::unordered_map<std::string, int>* names) {
    OpenJoint& top = open->back();
    BvhJoint& joint = clip->joints[top.index];
    if (t.end() || EqualsNoCase(t.text, "MOTION")) {
      return Error(t.line, "expected '}' closing joint " + JointLabel(*clip, top.index) +
                               ", found " + Quote(t));
    }
    if (EqualsNoCase(t.text, "OFFSET")) {
      if (top.has_offset) {
        return Error(t.line, "expected one OFFSET in joint '" + joint.name + "', found a second");
      }
      top.has_offset = true;
      return ReadOffset("joint '" + joint.name + "'", &joint.offset);
    }
    if (EqualsNoCase(t.text, "CHANNELS")) {
      if (top.has_channels) {
        return Error(t.line,
                     "expected one CHANNELS line in joint '" + joint.name + "', found a second");
      }
      top.has_channels = true;
      return ReadChannels(t, &joint);
    }
    if (EqualsNoCase(t.text, "JOINT")) {
      return OpenJointBlock(t, top.index, clip, open, names);
    }
    if (EqualsNoCase(t.text, "End")) return ReadEndSite(t, &joint);
    if (t.text == "}") {
      if (!top.has_offset) {
        return Error(t.line, "expected an OFFSET in joint " + JointLabel(*clip, top.index) +
                                 " before its closing '}'");
      }
      open->pop_back();
      return Status::Ok();
    }
    BvhChannel channel;
    if (top.has_channels && ParseChannel(t.text, &channel)) {
      return Error(t.line, "expected " + std::to_string(joint.channels.size()) +
                               " channel names as CHANNELS of joint '" + joint.name +
                               "' says, found more: " + Quote(t));
    }
    return Error(t.line, "expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint '" +
                             joint.name + "', found " + Quote(t));
  }

  Status ParseHierarchy(BvhClip* clip) {
    const Token first = lex_.Next();
    if (first.end()) return Error(first.line, "expected 'HIERARCHY', found an empty file");
    if (!EqualsNoCase(first.text, "HIERARCHY")) {
      return Error(first.line, "expected 'HIERARCHY' at the start, found " + Quote(first));
    }
    std::unordered_map<std::string, int> names;
    std::vector<OpenJoint> open;
    Token t = lex_.Next();
    if (!EqualsNoCase(t.text, "ROOT")) {
      return Error(t.line, "expected 'ROOT' after 'HIERARCHY', found " + Quote(t));
    }
    // several ROOT blocks may follow each other; MOTION ends the hierarchy
    while (EqualsNoCase(t.text, "ROOT")) {
      POSECAST_RETURN_IF_ERROR(OpenJointBlock(t, -1, clip, &open, &names));
      while (!open.empty()) {
        POSECAST_RETURN_IF_ERROR(JointBodyItem(lex_.Next(), clip, &open, &names));
      }
      t = lex_.Next();
    }
    if (!EqualsNoCase(t.text, "MOTION")) {
      return Error(t.line,
                   "expected 'MOTION' or another 'ROOT' after the hierarchy, found " + Quote(t));
    }
    // motion columns follow the joints in file order
    for (BvhJoint& joint : clip->joints) {
      joint.first_channel = clip->channel_count;
      clip->channel_count += static_cast<int>(joint.channels.size());
    }
    if (clip->channel_count == 0) {
      return Error(t.line, "expected at least one channel in the hierarchy, found none");
    }
    return Status::Ok();
  }

  // "Frames: 12", "Frames : 12"; "Frame Time: 0.01", "Frame Time : 0.01"
  Status ExpectLabel(std::string_view first, std::string_view second, const std::string& label) {
    Token t = lex_.Next();
    const int line = t.line;
    std::string_view word = t.text;
    if (!second.empty()) {
      if (!EqualsNoCase(word, first)) {
        return Error(line, "expected '" + label + "', found " + Quote(t));
      }
      t = lex_.Next();
      word = t.text;
      first = second;
    }
    if (EqualsNoCase(word, std::string(first) + ":")) return Status::Ok();
    if (EqualsNoCase(word, first) && lex_.Peek().text == ":") {
      lex_.Next();
      return Status::Ok();
    }
    return Error(line, "expected '" + label + "', found " + Quote(t));
  }

  Status ParseMotion(BvhClip* clip) {
    POSECAST_RETURN_IF_ERROR(ExpectLabel("Frames", "", "Frames:"));
    const Token count_token = lex_.Next();
    frames_line_ = count_token.line;
    int64_t frames = 0;
    if (!ParseInteger(count_token.text, &frames)) {
      return Error(count_token.line, "expected a whole number of frames after 'Frames:', found " +
                                         Quote(count_token));
    }
    if (frames < 1) {
      return Error(count_token.line, "expected at least one frame, found " + Quote(count_token));
    }
    POSECAST_RETURN_IF_ERROR(ExpectLabel("Frame", "Time", "Frame Time:"));
    const Token time_token = lex_.Next();
    double frame_time = 0;
    if (ParseNumber(time_token.text, &frame_time) != NumberKind::kFinite || frame_time <= 0) {
      return Error(time_token.line,
                   "expected a positive frame time in seconds, found " + Quote(time_token));
    }
    if (frames > kMaxFrames) {
      return Error(count_token.line, "expected at most " + std::to_string(kMaxFrames) +
                                         " frames, found " + Quote(count_token));
    }
    // every value takes at least one character and a separator: a frame count the rest of
    // the text cannot hold is not allocated for, it runs into the truncation error below
    const int64_t channels = clip->channel_count;
    const int64_t room = (static_cast<int64_t>(lex_.remaining()) + 1) / 2;
    const bool fits = frames <= room / channels;
    clip->frame_time_s = frame_time;
    if (fits) clip->motion.resize(frames, channels);
    int last_line = time_token.line;
    for (int64_t f = 0; f < frames; ++f) {
      for (int64_t c = 0; c < channels; ++c) {
        const Token t = lex_.Next();
        double v = 0;
        const NumberKind kind = ParseNumber(t.text, &v);
        if (kind == NumberKind::kFinite) {
          if (fits) clip->motion(f, c) = v;
          last_line = t.line;
          continue;
        }
        const std::string where = "value " + std::to_string(c + 1) + " of " +
                                  std::to_string(channels) + " in frame " + std::to_string(f + 1) +
                                  " of " + std::to_string(frames);
        if (t.end()) {
          return Error(last_line, "expected " + where +
                                      ", found end of file (the motion "
                                      "block is truncated)");
        }
        return Error(t.line, std::string(kind == NumberKind::kNotFinite ? "expected a finite "
                                                                        : "expected a ") +
                                 "number as " + where + ", found " + Quote(t));
      }
    }
    if (!fits) {
      return Error(count_token.line, "expected " + std::to_string(frames * channels) +
                                         " motion values, more than the file can hold");
    }
    // rows beyond the count (seen in the wild) are taken as the count says, with a warning;
    // anything else after the promised frames is an error
    int64_t extra_values = 0;
    int extra_line = 0;
    for (Token extra = lex_.Next(); !extra.end(); extra = lex_.Next()) {
      double v = 0;
      if (ParseNumber(extra.text, &v) != NumberKind::kFinite) {
        return Error(extra.line, "expected the end of the file after " + std::to_string(frames) +
                                     " frames of " + std::to_string(channels) +
                                     " values (as 'Frames:' says), found " + Quote(extra));
      }
      if (extra_values++ == 0) extra_line = extra.line;
    }
    if (extra_values % channels != 0) {
      return Error(extra_line,
                   "expected the end of the file after " + std::to_string(frames) + " frames of " +
                       std::to_string(channels) + " values (as 'Frames:' says), found " +
                       std::to_string(extra_values) + " more values, not a whole number of frames");
    }
    if (extra_values > 0) {
      clip->warnings.push_back(source_ + ":" + std::to_string(extra_line) + ": " +
                               std::to_string(extra_values / channels) + " motion rows after the " +
                               std::to_string(frames) +
                               " that 'Frames:' promises are not read (as Blender reads the file)");
    }
    return Status::Ok();
  }

  Lexer lex_;
  std::string source_;
  int frames_line_ = 0;
};

}  // namespace

StatusOr<BvhClip> ParseBvh(const std::string& text, const std::string& source,
                           const BvhParseOptions& options) {
  Parser parser(text, source);
  POSECAST_ASSIGN_OR_RETURN(BvhClip clip, parser.Run());
  switch (options.reference_frame) {
    case BvhParseOptions::ReferenceFrame::kKeep: clip.has_reference_frame = false; break;
    case BvhParseOptions::ReferenceFrame::kSkip: clip.has_reference_frame = true; break;
    case BvhParseOptions::ReferenceFrame::kDetect:
      clip.has_reference_frame = MeasureReferenceFrame(clip).IsReferenceFrame();
      break;
  }
  if (clip.has_reference_frame && clip.frame_count() < 2) {
    return InvalidArgumentError(source + ":" + std::to_string(parser.frames_line()) +
                                ": expected at least two frames when frame 0 is skipped as a "
                                "reference pose, found one");
  }
  return clip;
}

StatusOr<BvhClip> LoadBvh(const std::string& path, const BvhParseOptions& options) {
  // a folder opens as a stream whose size reads as the largest offset
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return InvalidArgumentError(path + ": is a directory, not a BVH file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open the BVH file");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) return IoError(path + ": cannot read the BVH file");
  if (size > kMaxFileBytes) {
    return InvalidArgumentError(path + ": expected a BVH file of at most 1 GiB, found " +
                                std::to_string(size) + " bytes");
  }
  in.seekg(0, std::ios::beg);
  std::string text(static_cast<size_t>(size), '\0');
  if (size > 0 && !in.read(text.data(), size)) {
    return IoError(path + ": cannot read the BVH file");
  }
  return ParseBvh(text, path, options);
}

}  // namespace posecast
