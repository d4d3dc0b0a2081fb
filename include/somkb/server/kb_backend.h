// SPDX-License-Identifier: BSD-3-Clause
//
// KbBackend: the server's Backend over a reason::KnowledgeBase (the product
// path of `somkb serve` and the local `somkb repl`). Asks run on the KB's
// snapshots in parallel; writes go to the KB, durable when they return.
// Prefixed IRIs in tells (knowrob:Cup67, rdf:type, xsd:double ...) are
// expanded with the prefixes rdf, rdfs, owl, xsd and knowrob.
#pragma once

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
  Result<nlohmann::json> Stats() override;

 private:
  reason::KnowledgeBase* kb_;
};

// A solution value as protocol JSON (protocol.h "Values in solutions").
nlohmann::json ValueToJson(const reason::Value& value);

// Expands a known prefix (knowrob:Cup67 -> http://knowrob.org/kb/knowrob.owl#Cup67);
// other text is returned unchanged.
std::string ExpandIri(const std::string& text);

}  // namespace somkb::server
