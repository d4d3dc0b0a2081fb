// SPDX-License-Identifier: BSD-3-Clause
//
// The extension point: a module (interpretation, articulation, cogmap)
// registers its foreign predicates and its rule files (kb-style .pl text,
// compiled into the module) once at start; every KnowledgeBase opened
// afterwards installs them, without edits to reason. A builtin reaches its
// query's KB snapshot and the KB's write path through KbAccess.
//
//   reason::RegisterExtension({"articulation",
//                              [](engine::Engine& e) { e.RegisterDet("articulation_model", 2, Fn);
//                                                      return Status::Ok(); },
//                              {{"articulation.pl", kArticulationRules}}});
//
// Register from an explicit init call of the module (a static initializer in
// a static library is dropped by the linker unless something references it).
//
// Thread safety: the registry is guarded; registering while a KB is being
// opened gives that KB the extension or not, never half of it. KbAccess is
// per query (one thread).
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/som/writer.h"
#include "somkb/store/snapshot.h"

namespace somkb::engine {
class CallContext;
class Engine;
}  // namespace somkb::engine

namespace somkb::reason {

// A rule file of an extension: consulted into every KB at open (not stored).
struct RuleFile {
  std::string name;  // for diagnostics, e.g. "articulation.pl"
  std::string text;  // Prolog clauses and directives
};

struct Extension {
  std::string name;  // unique among registered extensions
  // Registers the module's foreign predicates into a KB's engine; may be empty.
  std::function<Status(engine::Engine&)> register_builtins;
  // Consulted after reason's own kb/*.pl and before the KB's stored rules, in order.
  std::vector<RuleFile> rule_files;
};

// Adds `extension` to the process-wide registry. AlreadyExists when an
// extension of that name is registered; InvalidArgument for an empty name.
Status RegisterExtension(Extension extension);
// Removes an extension (KBs already open keep it). NotFound when absent.
Status UnregisterExtension(std::string_view name);
// Names of the registered extensions, in registration order.
std::vector<std::string> RegisteredExtensions();

// What a foreign predicate of an extension may use of its query's KB.
class KbAccess {
 public:
  virtual ~KbAccess() = default;
  // The store snapshot the query reads (after its own writes: the new state).
  virtual const store::Snapshot& snapshot() const = 0;
  // The query's reference time in seconds (AskOptions::time, or now).
  virtual double reference_time() const = 0;
  // Writes through the KB's serialized, durable write path (as
  // KnowledgeBase::Record): `write` fills a som::Writer over the current KB;
  // what it wrote is one transaction, and the query sees it afterwards.
  virtual Status Record(const std::function<Status(som::Writer&)>& write) = 0;
};

// The KbAccess of the query (or consulting directive) running `ctx`; throws a
// Prolog permission_error when the engine is not a KnowledgeBase's.
KbAccess& Access(engine::CallContext& ctx);

}  // namespace somkb::reason
