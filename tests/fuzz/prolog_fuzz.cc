// SPDX-License-Identifier: BSD-3-Clause
//
// libFuzzer harness: the Prolog reader and writer. Every term read from the
// input is written with writeq and read back: the result must be the same
// term (compared in canonical form, variables named by first occurrence).
// A syntax error is fine; a crash, a hang or a different term is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "engine/reader.h"
#include "engine/term_copy.h"
#include "engine/writer.h"

namespace {

using namespace somkb::engine;
using namespace somkb::engine::internal;

// Canonical text (no operators, quoted) with variables named _V0, _V1, ...
std::string Canonical(const Store& s, Cell t) {
  std::vector<uint64_t> vars;
  TermVariables(s, t, vars);
  std::unordered_map<uint64_t, std::string> names;
  for (size_t i = 0; i < vars.size(); ++i) names[vars[i]] = "_V" + std::to_string(i);
  WriteOptions o;
  o.quoted = true;
  o.ignore_ops = true;
  o.number_vars = false;
  std::string out;
  WriteTerm(out, s, t, o, DefaultOps(), 1200, &names);
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Reader reader(text, DefaultOps(), ReadOptions{});
  for (int n = 0; n < 32; ++n) {
    Store store;
    store.push_back(MakeAtomCell(Atoms().nil));
    ReadTerm rt;
    SyntaxError err;
    const int r = reader.Next(store, &rt, &err);
    if (r == 0) break;
    if (r < 0) {
      if (reader.AtEnd()) break;
      continue;
    }
    WriteOptions o;
    o.quoted = true;
    o.number_vars = false;
    std::string written;
    WriteTerm(written, store, rt.term, o, DefaultOps(), 1200, nullptr);
    const std::string want = Canonical(store, rt.term);
    Store back;
    back.push_back(MakeAtomCell(Atoms().nil));
    Reader again(written, DefaultOps(), ReadOptions{});
    ReadTerm rt2;
    SyntaxError err2;
    if (!again.ReadSingle(back, &rt2, &err2)) {
      std::fprintf(stderr, "writeq output does not read back: %s\n  error: %s\n", written.c_str(),
                   err2.message.c_str());
      std::abort();
    }
    const std::string got = Canonical(back, rt2.term);
    if (got != want) {
      std::fprintf(stderr,
                   "round trip changed the term\n  writeq: %s\n  before: %s\n  after:  %s\n",
                   written.c_str(), want.c_str(), got.c_str());
      std::abort();
    }
  }
  return 0;
}
