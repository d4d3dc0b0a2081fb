// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/server/protocol.h"

#include <cmath>
#include <exception>
#include <limits>

namespace somkb::server {

namespace {

using nlohmann::json;

constexpr std::string_view kCodeNames[] = {
    "bad_json",      "unknown_op", "bad_field", "too_large", "syntax_error",      "exception",
    "timeout",       "resource",   "not_found", "io_error",  "permission_denied", "busy",
    "shutting_down", "cancelled",  "internal",  "read_only",
};

std::string TypeName(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "an integer";
    case json::value_t::number_float:
      return "a number";
    case json::value_t::string:
      return "a string";
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    default:
      return "an unsupported value";
  }
}

DecodeError FieldError(const RequestId& id,
                       const std::string& field,
                       const std::string& want,
                       const json* got) {
  std::string msg = "field \"" + field + "\" ";
  if (got == nullptr) {
    msg += "is missing: add it as " + want;
  } else {
    msg += "must be " + want + ", not " + TypeName(*got);
  }
  return {id, ErrorCode::kBadField, msg};
}

const json* Find(const json& obj, const char* key) {
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

bool IsNonNegativeInteger(const json& v) {
  if (v.is_number_unsigned()) return true;
  if (v.is_number_integer()) return v.get<int64_t>() >= 0;
  return false;
}

Result<RdfNode> DecodeNode(const json& v,
                           bool allow_literal,
                           bool allow_any,
                           const std::string& where) {
  RdfNode node;
  if (v.is_null() && allow_any) {
    node.kind = RdfNode::Kind::kAny;
    return node;
  }
  if (v.is_string()) {
    node.text = v.get<std::string>();
    if (node.text.empty())
      return InvalidArgumentError(where + " is an empty IRI: give a full or prefixed IRI");
    return node;
  }
  if (allow_literal) {
    node.kind = RdfNode::Kind::kLiteral;
    if (v.is_boolean()) {
      node.text = v.get<bool>() ? "true" : "false";
      node.datatype = "http://www.w3.org/2001/XMLSchema#boolean";
      return node;
    }
    if (v.is_number_integer() || v.is_number_unsigned()) {
      node.text = v.dump();
      node.datatype = "http://www.w3.org/2001/XMLSchema#integer";
      return node;
    }
    if (v.is_number_float()) {
      double d = v.get<double>();
      if (!std::isfinite(d)) return InvalidArgumentError(where + " is not a finite number");
      node.text = v.dump();
      node.datatype = "http://www.w3.org/2001/XMLSchema#double";
      return node;
    }
    if (v.is_object()) {
      const json* lit = Find(v, "literal");
      if (lit == nullptr || !lit->is_string())
        return InvalidArgumentError(where +
                                    " must have \"literal\" as a string, e.g. "
                                    "{\"literal\":\"0.5\",\"type\":\"xsd:double\"}");
      node.text = lit->get<std::string>();
      if (const json* t = Find(v, "type")) {
        if (!t->is_string())
          return InvalidArgumentError(where + ".type must be a datatype IRI string");
        node.datatype = t->get<std::string>();
      }
      if (const json* l = Find(v, "lang")) {
        if (!l->is_string())
          return InvalidArgumentError(where + ".lang must be a language tag string");
        node.lang = l->get<std::string>();
      }
      if (!node.datatype.empty() && !node.lang.empty())
        return InvalidArgumentError(where + " has both \"type\" and \"lang\": keep one");
      return node;
    }
  }
  return InvalidArgumentError(
      where + " must be " +
      (allow_literal ? "an IRI string, a number, a boolean or a literal object" : "an IRI string") +
      (allow_any ? " (or null)" : "") + ", not " + TypeName(v));
}

json EncodeNode(const RdfNode& node) {
  switch (node.kind) {
    case RdfNode::Kind::kAny:
      return nullptr;
    case RdfNode::Kind::kIri:
      return node.text;
    case RdfNode::Kind::kLiteral: {
      json o = {{"literal", node.text}};
      if (!node.datatype.empty()) o["type"] = node.datatype;
      if (!node.lang.empty()) o["lang"] = node.lang;
      return o;
    }
  }
  return nullptr;
}

std::variant<Request, DecodeError> DecodeTriples(const RequestId& id,
                                                 const json& obj,
                                                 bool allow_any,
                                                 std::vector<RdfTriple>* triples) {
  const json* t = Find(obj, "triples");
  if (t == nullptr || !t->is_array())
    return FieldError(id, "triples", "an array of [subject, predicate, object] arrays", t);
  triples->reserve(t->size());
  for (size_t i = 0; i < t->size(); ++i) {
    auto r = DecodeTriple((*t)[i], allow_any, "triples[" + std::to_string(i) + "]");
    if (!r.ok()) return DecodeError{id, ErrorCode::kBadField, r.status().message()};
    triples->push_back(std::move(r).value());
  }
  return Request{};
}

std::optional<DecodeError> OptionalTime(const RequestId& id,
                                        const json& obj,
                                        std::optional<double>* time) {
  const json* t = Find(obj, "time");
  if (t == nullptr || t->is_null()) return std::nullopt;
  if (!t->is_number()) return FieldError(id, "time", "a number of seconds since the epoch", t);
  double d = t->get<double>();
  if (!std::isfinite(d)) return FieldError(id, "time", "a finite number", t);
  *time = d;
  return std::nullopt;
}

std::variant<Request, DecodeError> DecodeBody(const RequestId& id, const json& obj) {
  const json* op = Find(obj, "op");
  if (op == nullptr || !op->is_string())
    return FieldError(id, "op",
                      "a string: ask, tell, forget, perceive, load, import, stats or hello", op);
  const std::string& name = op->get_ref<const std::string&>();
  Request req;
  req.id = id;
  if (name == "ask") {
    AskRequest ask;
    const json* q = Find(obj, "query");
    if (q == nullptr || !q->is_string()) return FieldError(id, "query", "the goal as a string", q);
    ask.query = q->get<std::string>();
    if (const json* l = Find(obj, "limit"); l != nullptr && !l->is_null()) {
      if (!IsNonNegativeInteger(*l))
        return FieldError(id, "limit", "an integer >= 0 (0: no limit)", l);
      ask.limit = l->get<uint64_t>();
    }
    if (const json* t = Find(obj, "timeout_ms"); t != nullptr && !t->is_null()) {
      if (!IsNonNegativeInteger(*t) || t->get<uint64_t>() == 0 ||
          t->get<uint64_t>() > std::numeric_limits<uint32_t>::max())
        return FieldError(id, "timeout_ms", "an integer number of milliseconds > 0", t);
      ask.timeout_ms = static_cast<uint32_t>(t->get<uint64_t>());
    }
    if (auto e = OptionalTime(id, obj, &ask.time)) return *e;
    if (const json* f = Find(obj, "format"); f != nullptr && !f->is_null()) {
      if (!f->is_string() || (*f != "json" && *f != "text"))
        return FieldError(id, "format", "\"json\" or \"text\"", f);
      ask.text_format = *f == "text";
    }
    if (const json* r = Find(obj, "read_only"); r != nullptr && !r->is_null()) {
      if (!r->is_boolean()) return FieldError(id, "read_only", "true or false", r);
      ask.read_only = r->get<bool>();
    }
    req.body = std::move(ask);
    return req;
  }
  if (name == "tell") {
    TellRequest tell;
    if (const json* g = Find(obj, "graph"); g != nullptr) {
      if (!g->is_string() || g->get_ref<const std::string&>().empty())
        return FieldError(id, "graph", "a non-empty graph name such as \"A\"", g);
      tell.graph = g->get<std::string>();
    }
    const json* c = Find(obj, "clauses");
    const json* t = Find(obj, "triples");
    if (c != nullptr && t != nullptr)
      return DecodeError{id, ErrorCode::kBadField,
                         "a tell has either \"triples\" or \"clauses\", not both: send two tells"};
    if (c != nullptr) {
      if (!c->is_string()) return FieldError(id, "clauses", "Prolog clause text as a string", c);
      tell.clauses = c->get<std::string>();
      if (const json* n = Find(obj, "name"); n != nullptr) {
        if (!n->is_string() || n->get_ref<const std::string&>().empty())
          return FieldError(id, "name", "a rule source name such as \"told.pl\"", n);
        tell.name = n->get<std::string>();
      }
    } else {
      if (t == nullptr)
        return DecodeError{id, ErrorCode::kBadField,
                           "a tell needs \"triples\" ([[s,p,o],...]) or \"clauses\" (Prolog text)"};
      auto r = DecodeTriples(id, obj, false, &tell.triples);
      if (auto* e = std::get_if<DecodeError>(&r)) return *e;
    }
    req.body = std::move(tell);
    return req;
  }
  if (name == "forget") {
    ForgetRequest forget;
    if (const json* g = Find(obj, "graph"); g != nullptr && !g->is_null()) {
      if (!g->is_string() || g->get_ref<const std::string&>().empty())
        return FieldError(id, "graph", "a non-empty graph name, or null for every graph", g);
      forget.graph = g->get<std::string>();
    }
    auto r = DecodeTriples(id, obj, true, &forget.patterns);
    if (auto* e = std::get_if<DecodeError>(&r)) return *e;
    req.body = std::move(forget);
    return req;
  }
  if (name == "perceive") {
    PerceiveRequest p;
    const json* o = Find(obj, "object");
    if (o == nullptr || !o->is_string() || o->get_ref<const std::string&>().empty())
      return FieldError(id, "object", "the object's IRI as a string", o);
    p.object = o->get<std::string>();
    const json* pose = Find(obj, "pose");
    if (pose == nullptr || !pose->is_array() || pose->size() != 16)
      return FieldError(id, "pose", "an array of 16 numbers (row-major 4x4 matrix)", pose);
    for (size_t i = 0; i < 16; ++i) {
      const json& x = (*pose)[i];
      if (!x.is_number() || !std::isfinite(x.get<double>()))
        return FieldError(id, "pose[" + std::to_string(i) + "]", "a finite number", &x);
      p.pose[i] = x.get<double>();
    }
    if (auto e = OptionalTime(id, obj, &p.time)) return *e;
    req.body = p;
    return req;
  }
  if (name == "load") {
    const json* path = Find(obj, "path");
    if (path == nullptr || !path->is_string() || path->get_ref<const std::string&>().empty())
      return FieldError(id, "path", "a file path the server can read, as a string", path);
    LoadRequest load{path->get<std::string>(), ""};
    if (const json* g = Find(obj, "graph"); g != nullptr && !g->is_null()) {
      if (!g->is_string()) return FieldError(id, "graph", "a graph name such as \"A\"", g);
      load.graph = g->get<std::string>();
    }
    req.body = std::move(load);
    return req;
  }
  if (name == "stats") {
    req.body = StatsRequest{};
    return req;
  }
  if (name == "hello") {
    HelloRequest hello;
    if (const json* r = Find(obj, "read_only"); r != nullptr && !r->is_null()) {
      if (!r->is_boolean()) return FieldError(id, "read_only", "true or false", r);
      hello.read_only = r->get<bool>();
    }
    req.body = hello;
    return req;
  }
  if (name == "import") {
    const json* cap = Find(obj, "capture");
    if (cap == nullptr || !cap->is_string() || cap->get_ref<const std::string&>().empty())
      return FieldError(id, "capture", "a capture folder the server can read, as a string", cap);
    ImportRequest imp;
    imp.capture = cap->get<std::string>();
    for (auto [field, target] : {std::pair{"out", &imp.out}, std::pair{"name", &imp.name}}) {
      if (const json* f = Find(obj, field); f != nullptr && !f->is_null()) {
        if (!f->is_string()) return FieldError(id, field, "a string", f);
        *target = f->get<std::string>();
      }
    }
    req.body = std::move(imp);
    return req;
  }
  return DecodeError{
      id, ErrorCode::kUnknownOp,
      "unknown op \"" + name + "\": use ask, tell, forget, perceive, load, import, stats or hello"};
}

void AppendLine(const json& j, std::string* out) {
  out->append(j.dump(-1, ' ', false, json::error_handler_t::replace));
  out->push_back('\n');
}

}  // namespace

std::string_view ErrorCodeName(ErrorCode code) {
  auto i = static_cast<size_t>(code);
  if (i >= std::size(kCodeNames)) return "internal";
  return kCodeNames[i];
}

ErrorCode ErrorCodeFromName(std::string_view name) {
  for (size_t i = 0; i < std::size(kCodeNames); ++i) {
    if (kCodeNames[i] == name) return static_cast<ErrorCode>(i);
  }
  return ErrorCode::kInternal;
}

ErrorCode ErrorCodeFromStatus(const Status& status, bool for_ask) {
  switch (status.code()) {
    case StatusCode::kInvalidArgument:
      return for_ask ? ErrorCode::kSyntaxError : ErrorCode::kBadField;
    case StatusCode::kDeadlineExceeded:
      return ErrorCode::kTimeout;
    case StatusCode::kResourceExhausted:
      return ErrorCode::kResource;
    case StatusCode::kNotFound:
      return ErrorCode::kNotFound;
    case StatusCode::kIOError:
    case StatusCode::kCorruption:
      return ErrorCode::kIoError;
    case StatusCode::kPermissionDenied:
      return ErrorCode::kPermissionDenied;
    case StatusCode::kCancelled:
      return ErrorCode::kCancelled;
    case StatusCode::kFailedPrecondition:
    case StatusCode::kAlreadyExists:
      return for_ask ? ErrorCode::kException : ErrorCode::kBadField;
    case StatusCode::kUnimplemented:
      return ErrorCode::kBadField;
    case StatusCode::kOk:
    case StatusCode::kInternal:
      return ErrorCode::kInternal;
  }
  return ErrorCode::kInternal;
}

Status StatusFromError(ErrorCode code, const std::string& message) {
  std::string m = std::string(ErrorCodeName(code)) + ": " + message;
  switch (code) {
    case ErrorCode::kBadJson:
    case ErrorCode::kUnknownOp:
    case ErrorCode::kBadField:
    case ErrorCode::kSyntaxError:
      return InvalidArgumentError(m);
    case ErrorCode::kException:
      return FailedPreconditionError(m);
    case ErrorCode::kTooLarge:
    case ErrorCode::kResource:
    case ErrorCode::kBusy:
      return ResourceExhaustedError(m);
    case ErrorCode::kTimeout:
      return DeadlineExceededError(m);
    case ErrorCode::kNotFound:
      return NotFoundError(m);
    case ErrorCode::kIoError:
      return IOError(m);
    case ErrorCode::kPermissionDenied:
      return PermissionDeniedError(m);
    case ErrorCode::kShuttingDown:
      return FailedPreconditionError(m);
    case ErrorCode::kCancelled:
      return CancelledError(m);
    case ErrorCode::kInternal:
      return InternalError(m);
    case ErrorCode::kReadOnly:
      return PermissionDeniedError(m);
  }
  return InternalError(m);
}

bool Request::IsWrite() const {
  return !std::holds_alternative<AskRequest>(body) && !std::holds_alternative<StatsRequest>(body) &&
         !std::holds_alternative<HelloRequest>(body);
}

Result<RdfTriple> DecodeTriple(const json& value, bool allow_any, const std::string& where) {
  if (!value.is_array() || value.size() != 3)
    return InvalidArgumentError(where + " must be an array [subject, predicate, object], not " +
                                (value.is_array()
                                     ? "an array of " + std::to_string(value.size()) + " items"
                                     : TypeName(value)));
  RdfTriple t;
  SOMKB_ASSIGN_OR_RETURN(t.subject,
                         DecodeNode(value[0], false, allow_any, where + "[0] (subject)"));
  SOMKB_ASSIGN_OR_RETURN(t.predicate,
                         DecodeNode(value[1], false, allow_any, where + "[1] (predicate)"));
  SOMKB_ASSIGN_OR_RETURN(t.object, DecodeNode(value[2], true, allow_any, where + "[2] (object)"));
  return t;
}

json EncodeTriple(const RdfTriple& triple) {
  return json::array(
      {EncodeNode(triple.subject), EncodeNode(triple.predicate), EncodeNode(triple.object)});
}

std::variant<Request, DecodeError> DecodeRequest(std::string_view line) {
  json obj;
  try {
    obj = json::parse(line.begin(), line.end());
  } catch (const json::parse_error& e) {
    return DecodeError{nullptr, ErrorCode::kBadJson,
                       std::string("the request is not valid JSON (") + e.what() +
                           "): send one JSON object per line"};
  } catch (const std::exception& e) {
    return DecodeError{nullptr, ErrorCode::kBadJson,
                       std::string("cannot read the request: ") + e.what()};
  }
  if (!obj.is_object())
    return DecodeError{nullptr, ErrorCode::kBadJson,
                       "a request must be a JSON object such as {\"id\":1,\"op\":\"stats\"}, not " +
                           TypeName(obj)};
  const json* id = Find(obj, "id");
  if (id == nullptr || !(id->is_string() || id->is_number_integer() || id->is_number_unsigned()))
    return FieldError(nullptr, "id", "an integer or a string, echoed in the replies", id);
  try {
    return DecodeBody(*id, obj);
  } catch (const std::exception& e) {
    return DecodeError{*id, ErrorCode::kBadField,
                       std::string("cannot read the request: ") + e.what()};
  }
}

void AppendJsonString(std::string_view text, std::string* out) {
  // Printable ASCII needs no escape; anything else is left to nlohmann, so
  // that the bytes are exactly those json(text).dump() writes.
  for (unsigned char c : text) {
    if (c < 0x20 || c >= 0x7f || c == '"' || c == '\\') {
      out->append(json(std::string(text)).dump(-1, ' ', false, json::error_handler_t::replace));
      return;
    }
  }
  out->push_back('"');
  out->append(text);
  out->push_back('"');
}

void AppendBindings(const Bindings& bindings, std::string* out) {
  // Written by hand to keep the variables in goal order (json objects sort).
  out->push_back('{');
  bool first = true;
  for (const auto& [name, value] : bindings) {
    if (!first) out->push_back(',');
    first = false;
    AppendJsonString(name, out);
    out->push_back(':');
    out->append(value.dump(-1, ' ', false, json::error_handler_t::replace));
  }
  out->push_back('}');
}

void AppendSolutionStart(const RequestId& id, std::string* out) {
  out->append("{\"id\":");
  out->append(id.dump(-1, ' ', false, json::error_handler_t::replace));
  out->append(",\"solution\":");
}

void AppendSolutionEnd(std::string* out) { out->append("}\n"); }

void AppendSolution(const RequestId& id, const Bindings& bindings, std::string* out) {
  AppendSolutionStart(id, out);
  AppendBindings(bindings, out);
  AppendSolutionEnd(out);
}

void AppendDone(const RequestId& id, uint64_t count, std::string* out) {
  AppendLine(json{{"id", id}, {"done", true}, {"count", count}}, out);
}

void AppendDoneWith(const RequestId& id,
                    std::string_view key,
                    const json& value,
                    std::string* out) {
  json j{{"id", id}, {"done", true}};
  j[std::string(key)] = value;
  AppendLine(j, out);
}

void AppendDoneFields(const RequestId& id, const json& fields, std::string* out) {
  json j{{"id", id}, {"done", true}};
  for (auto it = fields.begin(); it != fields.end(); ++it) j[it.key()] = it.value();
  AppendLine(j, out);
}

void AppendError(const RequestId& id, ErrorCode code, std::string_view message, std::string* out) {
  AppendLine(json{{"id", id},
                  {"error", {{"code", ErrorCodeName(code)}, {"message", std::string(message)}}}},
             out);
}

std::string EncodeAsk(const RequestId& id, const AskRequest& ask) {
  json j{{"id", id}, {"op", "ask"}, {"query", ask.query}};
  if (ask.limit != 0) j["limit"] = ask.limit;
  if (ask.timeout_ms) j["timeout_ms"] = *ask.timeout_ms;
  if (ask.time) j["time"] = *ask.time;
  if (ask.text_format) j["format"] = "text";
  if (ask.read_only) j["read_only"] = true;
  std::string s;
  AppendLine(j, &s);
  return s;
}

std::string EncodeTell(const RequestId& id, const TellRequest& tell) {
  json j{{"id", id}, {"op", "tell"}};
  if (tell.clauses) {
    j["clauses"] = *tell.clauses;
    j["name"] = tell.name;
  } else {
    json arr = json::array();
    for (const auto& t : tell.triples) arr.push_back(EncodeTriple(t));
    j["triples"] = std::move(arr);
    j["graph"] = tell.graph;
  }
  std::string s;
  AppendLine(j, &s);
  return s;
}

}  // namespace somkb::server
