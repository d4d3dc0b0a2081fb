// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/server/protocol.h"

#include <gtest/gtest.h>

namespace somkb::server {
namespace {

using nlohmann::json;

DecodeError DecodeFails(std::string_view line) {
  auto r = DecodeRequest(line);
  EXPECT_TRUE(std::holds_alternative<DecodeError>(r)) << line;
  if (auto* e = std::get_if<DecodeError>(&r)) return *e;
  return {};
}

Request DecodeOk(std::string_view line) {
  auto r = DecodeRequest(line);
  if (auto* e = std::get_if<DecodeError>(&r)) {
    ADD_FAILURE() << line << " -> " << ErrorCodeName(e->code) << ": " << e->message;
    return {};
  }
  return std::get<Request>(std::move(r));
}

TEST(ProtocolTest, DecodesAskWithAllFields) {
  Request r = DecodeOk(
      R"J({"id":7,"op":"ask","query":"p(X)","limit":3,"timeout_ms":250,"time":1377777000.5,"format":"text"})J");
  EXPECT_EQ(r.id, 7);
  const auto& a = std::get<AskRequest>(r.body);
  EXPECT_EQ(a.query, "p(X)");
  EXPECT_EQ(a.limit, 3u);
  EXPECT_EQ(a.timeout_ms.value(), 250u);
  EXPECT_DOUBLE_EQ(a.time.value(), 1377777000.5);
  EXPECT_TRUE(a.text_format);
  EXPECT_FALSE(r.IsWrite());
}

TEST(ProtocolTest, AskDefaultsAndStringId) {
  Request r = DecodeOk(R"J({"id":"q-1","op":"ask","query":"true"})J");
  EXPECT_EQ(r.id, "q-1");
  const auto& a = std::get<AskRequest>(r.body);
  EXPECT_EQ(a.limit, 0u);
  EXPECT_FALSE(a.timeout_ms.has_value());
  EXPECT_FALSE(a.time.has_value());
  EXPECT_FALSE(a.text_format);
}

TEST(ProtocolTest, InvalidJsonIsBadJson) {
  auto e = DecodeFails(R"J({"id":1,"op":"ask","query":)J");
  EXPECT_EQ(e.code, ErrorCode::kBadJson);
  EXPECT_TRUE(e.id.is_null());
  EXPECT_EQ(DecodeFails("[1,2]").code, ErrorCode::kBadJson);
  EXPECT_EQ(DecodeFails("\xff\xfe").code, ErrorCode::kBadJson);
}

TEST(ProtocolTest, MissingOrBadIdIsBadField) {
  auto e = DecodeFails(R"J({"op":"stats"})J");
  EXPECT_EQ(e.code, ErrorCode::kBadField);
  EXPECT_NE(e.message.find("\"id\""), std::string::npos) << e.message;
  EXPECT_EQ(DecodeFails(R"J({"id":1.5,"op":"stats"})J").code, ErrorCode::kBadField);
  EXPECT_EQ(DecodeFails(R"J({"id":[1],"op":"stats"})J").code, ErrorCode::kBadField);
}

TEST(ProtocolTest, UnknownOpEchoesId) {
  auto e = DecodeFails(R"J({"id":9,"op":"dance"})J");
  EXPECT_EQ(e.code, ErrorCode::kUnknownOp);
  EXPECT_EQ(e.id, 9);
  EXPECT_NE(e.message.find("dance"), std::string::npos);
}

TEST(ProtocolTest, WrongFieldTypesNameTheField) {
  struct Case {
    const char* line;
    const char* field;
  } cases[] = {
      {R"J({"id":1,"op":"ask","query":42})J", "query"},
      {R"J({"id":1,"op":"ask"})J", "query"},
      {R"J({"id":1,"op":"ask","query":"p","limit":-1})J", "limit"},
      {R"J({"id":1,"op":"ask","query":"p","limit":"3"})J", "limit"},
      {R"J({"id":1,"op":"ask","query":"p","timeout_ms":0})J", "timeout_ms"},
      {R"J({"id":1,"op":"ask","query":"p","time":"now"})J", "time"},
      {R"J({"id":1,"op":"ask","query":"p","format":"xml"})J", "format"},
      {R"J({"id":1,"op":"tell","triples":{"s":1}})J", "triples"},
      {R"J({"id":1,"op":"tell","triples":[["a","b"]]})J", "triples[0]"},
      {R"J({"id":1,"op":"tell","triples":[["a",3,"c"]]})J", "triples[0][1]"},
      {R"J({"id":1,"op":"tell","triples":[["a","b",{"lit":"x"}]]})J", "triples[0][2]"},
      {R"J({"id":1,"op":"tell","clauses":7})J", "clauses"},
      {R"J({"id":1,"op":"tell","triples":[],"graph":5})J", "graph"},
      {R"J({"id":1,"op":"perceive","object":"o","pose":[1,2,3]})J", "pose"},
      {R"J({"id":1,"op":"perceive","object":"o","pose":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,"x",1]})J",
       "pose[14]"},
      {R"J({"id":1,"op":"perceive","pose":[]})J", "object"},
      {R"J({"id":1,"op":"load"})J", "path"},
      {R"J({"id":1,"op":7})J", "op"},
  };
  for (const auto& c : cases) {
    auto e = DecodeFails(c.line);
    EXPECT_EQ(e.code, ErrorCode::kBadField) << c.line;
    EXPECT_EQ(e.id, 1) << c.line;
    EXPECT_NE(e.message.find(c.field), std::string::npos) << c.line << " -> " << e.message;
  }
}

TEST(ProtocolTest, DecodesTellTriplesWithLiterals) {
  Request r = DecodeOk(
      R"J({"id":2,"op":"tell","graph":"S","triples":[["knowrob:Cup67","rdf:type","knowrob:Cup"],)J"
      R"J(["a","b",3],["a","b",0.25],["a","b",true],["a","b",{"literal":"m","type":"xsd:string"}],)J"
      R"J(["a","b",{"literal":"Tasse","lang":"de"}]]})J");
  EXPECT_TRUE(r.IsWrite());
  const auto& t = std::get<TellRequest>(r.body);
  EXPECT_EQ(t.graph, "S");
  ASSERT_EQ(t.triples.size(), 6u);
  EXPECT_EQ(t.triples[0].subject.text, "knowrob:Cup67");
  EXPECT_EQ(t.triples[0].object.kind, RdfNode::Kind::kIri);
  EXPECT_EQ(t.triples[1].object.kind, RdfNode::Kind::kLiteral);
  EXPECT_EQ(t.triples[1].object.text, "3");
  EXPECT_EQ(t.triples[1].object.datatype, "http://www.w3.org/2001/XMLSchema#integer");
  EXPECT_EQ(t.triples[2].object.datatype, "http://www.w3.org/2001/XMLSchema#double");
  EXPECT_EQ(t.triples[3].object.text, "true");
  EXPECT_EQ(t.triples[4].object.datatype, "xsd:string");
  EXPECT_EQ(t.triples[5].object.lang, "de");
  // Round trip through the client encoder.
  Request again = DecodeOk(EncodeTell(2, t));
  const auto& t2 = std::get<TellRequest>(again.body);
  ASSERT_EQ(t2.triples.size(), 6u);
  EXPECT_EQ(t2.triples[5].object.lang, "de");
  EXPECT_EQ(t2.triples[2].object.text, t.triples[2].object.text);
}

TEST(ProtocolTest, TellNeedsExactlyOneOfTriplesAndClauses) {
  EXPECT_EQ(DecodeFails(R"J({"id":1,"op":"tell"})J").code, ErrorCode::kBadField);
  EXPECT_EQ(DecodeFails(R"J({"id":1,"op":"tell","triples":[],"clauses":"a."})J").code,
            ErrorCode::kBadField);
  Request r = DecodeOk(R"J({"id":1,"op":"tell","clauses":"p(1). q(X) :- p(X)."})J");
  EXPECT_EQ(std::get<TellRequest>(r.body).clauses.value(), "p(1). q(X) :- p(X).");
}

TEST(ProtocolTest, ForgetAllowsWildcards) {
  Request r = DecodeOk(R"J({"id":3,"op":"forget","triples":[["knowrob:Cup67",null,null]]})J");
  const auto& f = std::get<ForgetRequest>(r.body);
  ASSERT_EQ(f.patterns.size(), 1u);
  EXPECT_EQ(f.patterns[0].predicate.kind, RdfNode::Kind::kAny);
  EXPECT_FALSE(f.graph.has_value());
  // Tell does not.
  EXPECT_EQ(DecodeFails(R"J({"id":3,"op":"tell","triples":[["a",null,"c"]]})J").code,
            ErrorCode::kBadField);
}

TEST(ProtocolTest, DecodesPerceiveLoadStats) {
  Request p = DecodeOk(
      R"J({"id":4,"op":"perceive","object":"knowrob:Cup67","pose":[1,0,0,0.5,0,1,0,1.5,0,0,1,0.8,0,0,0,1],"time":12.5})J");
  const auto& pr = std::get<PerceiveRequest>(p.body);
  EXPECT_EQ(pr.object, "knowrob:Cup67");
  EXPECT_DOUBLE_EQ(pr.pose[3], 0.5);
  EXPECT_DOUBLE_EQ(pr.pose[11], 0.8);
  EXPECT_DOUBLE_EQ(pr.time.value(), 12.5);
  EXPECT_EQ(std::get<LoadRequest>(DecodeOk(R"J({"id":5,"op":"load","path":"/x.ttl"})J").body).path,
            "/x.ttl");
  Request s = DecodeOk(R"J({"id":6,"op":"stats"})J");
  EXPECT_TRUE(std::holds_alternative<StatsRequest>(s.body));
  EXPECT_FALSE(s.IsWrite());
}

TEST(ProtocolTest, EncodesRepliesOnePerLine) {
  std::string out;
  Bindings b{{"B", "http://knowrob.org/kb/knowrob.owl#Drawer1"},
             {"Points", json::array({json::array({0.1, 0.2}), json::array({0.3, 0.4})})},
             {"N", 3}};
  AppendSolution(1, b, &out);
  AppendDone(1, 1, &out);
  AppendError("x", ErrorCode::kTimeout, "took too long", &out);
  auto first_nl = out.find('\n');
  ASSERT_NE(first_nl, std::string::npos);
  json sol = json::parse(out.substr(0, first_nl));
  EXPECT_EQ(sol["id"], 1);
  EXPECT_EQ(sol["solution"]["B"], "http://knowrob.org/kb/knowrob.owl#Drawer1");
  EXPECT_EQ(sol["solution"]["N"], 3);
  EXPECT_DOUBLE_EQ(sol["solution"]["Points"][1][0].get<double>(), 0.3);
  auto second_nl = out.find('\n', first_nl + 1);
  json done = json::parse(out.substr(first_nl + 1, second_nl - first_nl - 1));
  EXPECT_EQ(done, (json{{"id", 1}, {"done", true}, {"count", 1}}));
  json err = json::parse(out.substr(second_nl + 1));
  EXPECT_EQ(err["id"], "x");
  EXPECT_EQ(err["error"]["code"], "timeout");
  EXPECT_EQ(out.back(), '\n');
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 3);
}

TEST(ProtocolTest, InvalidUtf8InRepliesIsReplacedNotThrown) {
  std::string out;
  AppendError(1, ErrorCode::kSyntaxError, "bad byte \xff here", &out);
  json j = json::parse(out);
  EXPECT_EQ(j["error"]["code"], "syntax_error");
}

TEST(ProtocolTest, ErrorCodesRoundTripAndMapFromStatus) {
  for (int i = 0; i <= static_cast<int>(ErrorCode::kInternal); ++i) {
    auto code = static_cast<ErrorCode>(i);
    EXPECT_EQ(ErrorCodeFromName(ErrorCodeName(code)), code);
  }
  EXPECT_EQ(ErrorCodeFromStatus(InvalidArgumentError("x"), true), ErrorCode::kSyntaxError);
  EXPECT_EQ(ErrorCodeFromStatus(InvalidArgumentError("x"), false), ErrorCode::kBadField);
  EXPECT_EQ(ErrorCodeFromStatus(DeadlineExceededError("x"), true), ErrorCode::kTimeout);
  EXPECT_EQ(ErrorCodeFromStatus(ResourceExhaustedError("x"), true), ErrorCode::kResource);
  EXPECT_EQ(ErrorCodeFromStatus(FailedPreconditionError("x"), true), ErrorCode::kException);
  EXPECT_EQ(StatusFromError(ErrorCode::kTimeout, "slow").code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(StatusFromError(ErrorCode::kTimeout, "slow").message(), "timeout: slow");
}

TEST(ProtocolTest, EncodeAskRoundTrips) {
  AskRequest a;
  a.query = "member(X, [1,2])";
  a.limit = 1;
  a.timeout_ms = 5;
  a.time = 3.5;
  std::string line = EncodeAsk(11, a);
  ASSERT_EQ(line.back(), '\n');
  line.pop_back();
  Request r = DecodeOk(line);
  const auto& b = std::get<AskRequest>(r.body);
  EXPECT_EQ(b.query, a.query);
  EXPECT_EQ(b.limit, 1u);
  EXPECT_EQ(b.timeout_ms.value(), 5u);
  EXPECT_DOUBLE_EQ(b.time.value(), 3.5);
}

}  // namespace
}  // namespace somkb::server
