// SPDX-License-Identifier: BSD-3-Clause
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "somkb/reason/knowledge_base.h"

namespace somkb::reason {
namespace {

bool IsSoloChar(char c) { return c == '!' || c == ';' || c == ','; }

// Atom quoting as writeq/1 does it (SWI rules, enough for IRIs and names).
std::string QuoteAtom(const std::string& a) {
  if (a == "[]" || a == "{}" || a == "!" || a == ";" || a == ",") {
    return a == "," ? "','" : a;
  }
  bool plain = !a.empty() && a[0] >= 'a' && a[0] <= 'z';
  for (char c : a) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) plain = false;
  }
  if (plain) return a;
  const std::string symbols = "+-*/\\^<>=~:.?@#&$";
  bool symbolic = !a.empty();
  for (char c : a) {
    if (symbols.find(c) == std::string::npos) symbolic = false;
  }
  if (symbolic) return a;
  (void)IsSoloChar;
  std::string out = "'";
  for (char c : a) {
    switch (c) {
      case '\'':
        out += "\\'";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        out += c;
    }
  }
  out += "'";
  return out;
}

std::string FloatText(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  for (int prec = 15; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  std::string s = buf;
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  // swipl writes 1.0e10, not 1e+10.
  if (auto e = s.find('e'); e != std::string::npos && s.find('.') == std::string::npos) {
    s.insert(e, ".0");
  }
  return s;
}

nlohmann::ordered_json ToJsonValue(const Value& v) {
  switch (v.kind) {
    case Value::Kind::kAtom:
    case Value::Kind::kString:
      return v.text;
    case Value::Kind::kInteger:
      return v.integer;
    case Value::Kind::kFloat:
      if (!std::isfinite(v.real)) return FloatText(v.real);
      return v.real;
    case Value::Kind::kVariable:
      return nlohmann::ordered_json{{"var", v.text}};
    case Value::Kind::kTerm:
      return nlohmann::ordered_json{{"term", v.text}};
    case Value::Kind::kList: {
      nlohmann::ordered_json arr = nlohmann::ordered_json::array();
      for (const auto& a : v.args) arr.push_back(ToJsonValue(a));
      return arr;
    }
    case Value::Kind::kCompound: {
      nlohmann::ordered_json args = nlohmann::ordered_json::array();
      for (const auto& a : v.args) args.push_back(ToJsonValue(a));
      return nlohmann::ordered_json{{"functor", v.text}, {"args", args}};
    }
  }
  return nullptr;
}

}  // namespace

std::string Value::ToText() const {
  switch (kind) {
    case Kind::kAtom:
      return QuoteAtom(text);
    case Kind::kInteger:
      return std::to_string(integer);
    case Kind::kFloat:
      return FloatText(real);
    case Kind::kString: {
      std::string out = "\"";
      for (char c : text) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
      }
      return out + "\"";
    }
    case Kind::kVariable:
    case Kind::kTerm:
      return text;
    case Kind::kList: {
      std::string out = "[";
      for (size_t i = 0; i < args.size(); ++i) {
        if (i > 0) out += ", ";
        out += args[i].ToText();
      }
      return out + "]";
    }
    case Kind::kCompound: {
      // Infix for the few binary operators answers commonly hold.
      if (args.size() == 2 && (text == ":" || text == "-" || text == "=" || text == "+")) {
        return args[0].ToText() + text + args[1].ToText();
      }
      std::string out = QuoteAtom(text) + "(";
      for (size_t i = 0; i < args.size(); ++i) {
        if (i > 0) out += ", ";
        out += args[i].ToText();
      }
      return out + ")";
    }
  }
  return "";
}

std::string Value::ToJson() const { return ToJsonValue(*this).dump(); }

std::string Solution::ToText() const {
  // As swipl's top level: variables left unbound are not shown.
  std::string out;
  for (const auto& b : bindings) {
    if (b.value.kind == Value::Kind::kVariable) continue;
    if (!out.empty()) out += ",\n";
    out += b.name + " = " + b.value.ToText();
  }
  return out.empty() ? "true" : out;
}

std::string Solution::ToJson() const {
  nlohmann::ordered_json obj = nlohmann::ordered_json::object();
  for (const auto& b : bindings) obj[b.name] = ToJsonValue(b.value);
  return obj.dump();
}

}  // namespace somkb::reason
