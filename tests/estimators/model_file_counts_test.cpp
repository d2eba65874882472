// Model files whose CRC is valid but whose counts are not: a CRC proves that the bytes are the
// ones written, not that they are valid. Each must be refused with a message naming the file
// and the count, before libsvm (whose reader trusts every count) or an allocation sees it.
#include <unistd.h>

#include <filesystem>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "posecast/core/hash.h"
#include "posecast/core/rng.h"
#include "posecast/estimators/model_file.h"

namespace posecast {
namespace {

PoseModel SvmModel() {
  Rng rng(2);
  const int n = 60, d = 6;
  FeatureMatrix features(n, d);
  std::vector<Pose15> poses;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < d; ++k) features(i, k) = static_cast<float>(rng.Normal());
    features(i, i % d) += 3.0f;
    Pose15 p;
    for (int j = 0; j < kJointCount; ++j) p[j] = Eigen::Vector3d((i % d) * 0.3, j * 0.1, 0);
    poses.push_back(p);
  }
  PoseModel m;
  m.feature_name = "vfh";
  m.kind = ModelKind::kSvm;
  SvmOptions o;
  o.prototypes = 6;
  m.svm = std::move(SvmPoseEstimator::Train(features, poses, o)).value();
  return m;
}

void PutLe(std::string* bytes, size_t at, uint64_t v, int size) {
  for (int b = 0; b < size; ++b) (*bytes)[at + b] = static_cast<char>((v >> (8 * b)) & 0xff);
}

// the model file of `m` with `from` replaced by `to` in its libsvm text, the text's length, the
// payload's size and the header's CRC rewritten to match: only the counts are wrong
std::string Altered(const PoseModel& m, const std::string& from, const std::string& to) {
  std::string bytes = *SerializeModel(m);
  const size_t text = bytes.find("svm_type");
  const size_t at = bytes.find(from, text);
  EXPECT_NE(at, std::string::npos) << from;
  if (text == std::string::npos || at == std::string::npos) return bytes;
  bytes.replace(at, from.size(), to);
  const size_t text_bytes = m.svm.libsvm_model_text().size() + to.size() - from.size();
  PutLe(&bytes, text - 8, text_bytes, 8);  // the u64 before the text
  const size_t payload = bytes.size() - kModelFileHeaderBytes;
  PutLe(&bytes, kModelFileHeaderBytes - 16, payload, 8);
  PutLe(&bytes, kModelFileHeaderBytes - 8, Crc32(bytes.data() + kModelFileHeaderBytes, payload), 4);
  return bytes;
}

// "<key> <values...>" of the libsvm text
std::string Line(const std::string& text, const std::string& key) {
  const size_t at = text.find("\n" + key + " ");
  EXPECT_NE(at, std::string::npos) << key;
  return text.substr(at + 1, text.find('\n', at + 1) - at - 1);
}

TEST(ModelFileCounts, UntouchedFileLoads) {
  const PoseModel m = SvmModel();
  EXPECT_TRUE(ParseModel(Altered(m, "nr_sv", "nr_sv"), "svm.pcmodel").ok());
}

TEST(ModelFileCounts, NrSvThatDisagreesWithTotalSvIsRefused) {
  const PoseModel m = SvmModel();
  const std::string text = m.svm.libsvm_model_text();
  const std::string nr_sv = Line(text, "nr_sv"), total = Line(text, "total_sv");
  // one more support vector in the first class: the counts no longer add up
  std::string changed = nr_sv;
  const size_t digit = changed.find_first_of("0123456789");
  changed[digit] = changed[digit] == '9' ? '1' : static_cast<char>(changed[digit] + 1);
  auto parsed = ParseModel(Altered(m, nr_sv, changed), "svm.pcmodel");
  ASSERT_FALSE(parsed.ok());
  EXPECT_TRUE(std::regex_match(parsed.status().message(),
                               std::regex("svm\\.pcmodel: SVM model: libsvm text: 'nr_sv' sums "
                                          "to [0-9]+, 'total_sv' is " +
                                          total.substr(9))))
      << parsed.status().message();
}

TEST(ModelFileCounts, NegativeTotalSvIsRefused) {
  const PoseModel m = SvmModel();
  const std::string total = Line(m.svm.libsvm_model_text(), "total_sv");
  auto parsed = ParseModel(Altered(m, total, "total_sv -5"), "svm.pcmodel");
  ASSERT_FALSE(parsed.ok());
  // the header check, which runs first, names the line
  EXPECT_EQ(parsed.status().message(),
            "svm.pcmodel: SVM model: libsvm text line 5: 'total_sv' must be a non-negative "
            "integer");
}

TEST(ModelFileCounts, NegativeClassCountIsRefused) {
  const PoseModel m = SvmModel();
  const std::string nr_sv = Line(m.svm.libsvm_model_text(), "nr_sv");
  // the first class's count made negative: "nr_sv 4 3 ..." -> "nr_sv -4 3 ..."
  std::string changed = nr_sv;
  changed.insert(6, "-");
  auto parsed = ParseModel(Altered(m, nr_sv, changed), "svm.pcmodel");
  ASSERT_FALSE(parsed.ok());
  // the header check, which runs first, names the line and the value
  EXPECT_NE(
      parsed.status().message().find("'nr_sv' holds '-" + nr_sv.substr(6, nr_sv.find(' ', 6) - 6) +
                                     "', expected a count >= 0"),
      std::string::npos)
      << parsed.status().message();
}

TEST(ModelFileCounts, SupportVectorIndexOutsideTheFeaturesIsRefused) {
  const PoseModel m = SvmModel();
  // the features have 6 values: index 7 would be read from outside them
  auto parsed = ParseModel(Altered(m, " 6:", " 7:"), "svm.pcmodel");
  ASSERT_FALSE(parsed.ok());
  EXPECT_TRUE(std::regex_match(parsed.status().message(),
                               std::regex("svm\\.pcmodel: SVM model: libsvm text: support vector "
                                          "[0-9]+: index 7 must be in \\([0-9], 6\\]")))
      << parsed.status().message();
}

// found by the model fuzzer: libsvm reads its lines with fgets() and strlen(), so a NUL byte
// inside a support vector's line hid its second coefficient and libsvm passed NULL to strtod
TEST(ModelFileCounts, NulByteInTheTextIsRefused) {
  const PoseModel m = SvmModel();
  auto parsed = ParseModel(Altered(m, "SV\n", std::string("SV\n0\0", 5)), "svm.pcmodel");
  ASSERT_FALSE(parsed.ok());
  EXPECT_TRUE(std::regex_match(parsed.status().message(),
                               std::regex("svm\\.pcmodel: SVM model: libsvm text line [0-9]+: "
                                          "holds the control byte 0x00, expected plain text")))
      << parsed.status().message();
}

// libsvm takes an empty line for a support vector: the lines after it would be read one late
TEST(ModelFileCounts, EmptyLineAmongTheSupportVectorsIsRefused) {
  const PoseModel m = SvmModel();
  auto parsed = ParseModel(Altered(m, "SV\n", "SV\n\n"), "svm.pcmodel");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.status().message(),
            "svm.pcmodel: SVM model: libsvm text: support vector 1: the line is empty");
}

TEST(ModelFileCounts, SymlinkToDevZeroIsRefusedByName) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("posecast_zero_model_" + std::to_string(::getpid()) + ".pcmodel"))
                               .string();
  std::filesystem::remove(path);
  std::filesystem::create_symlink("/dev/zero", path);
  auto loaded = LoadModel(path);
  std::filesystem::remove(path);
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().message(),
            path + ": is a character device, expected a regular model file");
}

}  // namespace
}  // namespace posecast
