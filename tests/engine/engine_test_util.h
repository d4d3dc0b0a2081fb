// SPDX-License-Identifier: BSD-3-Clause
//
// Helpers for the engine's tests: an Engine with a program, and goals run to
// a printed answer.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "somkb/engine/engine.h"

namespace somkb::engine::testing {

class EngineFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    auto e = Engine::Create();
    ASSERT_TRUE(e.ok()) << e.status();
    engine_ = std::move(e).value();
  }

  void Load(std::string_view text) {
    std::vector<Diagnostic> diags;
    Status st = engine_->ConsultText(text, "<test>", &diags);
    ASSERT_TRUE(st.ok()) << st;
  }

  // "X = 1, Y = a" for the first solution, "false", or "error: <ball>".
  std::string Once(std::string_view goal, QueryOptions options = {}) {
    std::ostringstream out;
    if (options.output == nullptr) options.output = &out;
    auto q = engine_->StartQuery(goal, std::move(options));
    if (!q.ok()) return "syntax: " + q.status().message();
    Result<bool> r = q->Next();
    output_ = out.str();
    if (!r.ok()) return "error: " + q->exception().ToString();
    if (!*r) return "false";
    return q->BindingsText();
  }

  // Every solution's binding text.
  std::vector<std::string> All(std::string_view goal) {
    std::vector<std::string> out;
    std::ostringstream sink;
    QueryOptions options;
    options.output = &sink;
    auto q = engine_->StartQuery(goal, std::move(options));
    EXPECT_TRUE(q.ok()) << q.status();
    if (!q.ok()) return out;
    while (true) {
      Result<bool> r = q->Next();
      if (!r.ok()) {
        out.push_back("error: " + q->exception().ToString());
        break;
      }
      if (!*r) break;
      out.push_back(q->BindingsText());
    }
    return out;
  }

  // What the goal wrote (write/1 & co).
  std::string Output(std::string_view goal) {
    Once(goal);
    return output_;
  }

  std::unique_ptr<Engine> engine_;
  std::string output_;
};

}  // namespace somkb::engine::testing
