// SPDX-License-Identifier: BSD-3-Clause
//
// KbBackend: the server's Backend over a reason::KnowledgeBase (the product
// path of `somkb serve` and the local `somkb repl`). Asks run on the KB's
// snapshots in parallel; writes go to the KB, durable when they return.
// Prefixed IRIs in tells (knowrob:Cup67, rdf:type, unit:Centimeter ...) are
// expanded with the KB's prefix table, the one asks use (KnowledgeBase::ExpandIri).
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "somkb/reason/knowledge_base.h"
#include "somkb/server/backend.h"

namespace somkb::server {

class KbBackend : public Backend {
 public:
  // `kb` must outlive the backend.
  explicit KbBackend(reason::KnowledgeBase* kb) : kb_(kb) {}

  Result<std::unique_ptr<AskCursor>> Ask(const AskSpec& spec) override;
  Result<WriteResult> Tell(const TellRequest& request) override;
  Result<WriteResult> Forget(const ForgetRequest& request) override;
  Result<WriteResult> Perceive(const PerceiveRequest& request) override;
  Result<WriteResult> Load(const LoadRequest& request) override;
  // Runs the importer (set_importer); Unimplemented when none is set.
  Result<WriteResult> Import(const ImportRequest& request) override;
  Result<nlohmann::json> Stats() override;

  // Runs an import into the KB: `somkb serve` installs the same code `somkb
  // import` runs when the mapping pipeline is built in (server stays free of it).
  using Importer =
      std::function<Result<WriteResult>(reason::KnowledgeBase& kb, const ImportRequest& request)>;
  void set_importer(Importer importer) { importer_ = std::move(importer); }

 private:
  reason::KnowledgeBase* kb_;
  Importer importer_;
};

// A solution value as protocol JSON (protocol.h "Values in solutions").
nlohmann::json ValueToJson(const reason::Value& value);
// The same, written straight to `out`: the bytes of ValueToJson(value).dump().
void AppendValueJson(const reason::Value& value, std::string* out);

}  // namespace somkb::server
