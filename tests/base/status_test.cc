// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "somkb/base/result.h"

namespace somkb {
namespace {

Result<int> Half(int x) {
  if (x % 2 != 0) return InvalidArgumentError("odd number " + std::to_string(x));
  return x / 2;
}

Result<int> Quarter(int x) {
  SOMKB_ASSIGN_OR_RETURN(int h, Half(x));
  return Half(h);
}

TEST(StatusTest, ToStringNamesCodeAndMessage) {
  EXPECT_EQ(Status::Ok().ToString(), "ok");
  EXPECT_EQ(NotFoundError("no such file x.ttl").ToString(), "not_found: no such file x.ttl");
  EXPECT_EQ(IOError("disk full").WithContext("saving kb.db").message(), "saving kb.db: disk full");
}

TEST(ResultTest, PropagatesErrors) {
  EXPECT_EQ(*Quarter(8), 2);
  Result<int> r = Quarter(6);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(r.status().message(), "odd number 3");
  EXPECT_EQ(r.value_or(-1), -1);
}

}  // namespace
}  // namespace somkb
