#include "posecast/core/status.h"

#include <gtest/gtest.h>

namespace posecast {
namespace {

StatusOr<int> Half(int x) {
  if (x % 2) return InvalidArgumentError("'x' must be even, got " + std::to_string(x));
  return x / 2;
}

Status Chain(int x, int* out) {
  POSECAST_ASSIGN_OR_RETURN(int h, Half(x));
  POSECAST_ASSIGN_OR_RETURN(*out, Half(h));
  return Status::Ok();
}

TEST(StatusTest, CarriesCodeAndMessage) {
  const Status s = NotFoundError("walk.bvh: no such file");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.ToString(), "not found: walk.bvh: no such file");
  EXPECT_EQ(s.WithContext("scenario.yaml:3").message(), "scenario.yaml:3: walk.bvh: no such file");
  EXPECT_EQ(Status::Ok().ToString(), "OK");
}

TEST(StatusTest, MacrosPropagateTheFirstFailure) {
  int out = 0;
  EXPECT_TRUE(Chain(8, &out).ok());
  EXPECT_EQ(out, 2);
  const Status s = Chain(6, &out);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "'x' must be even, got 3");
}

TEST(StatusDeathTest, ValueOfFailureAborts) {
  StatusOr<int> r = Half(3);
  EXPECT_DEATH((void)r.value(), "value\\(\\) of a failed StatusOr");
}

}  // namespace
}  // namespace posecast
