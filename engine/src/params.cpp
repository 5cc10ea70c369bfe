#include "affordflow/engine/params.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace affordflow {

const char* param_kind_name(ParamKind kind) {
  switch (kind) {
    case ParamKind::kBool:
      return "bool";
    case ParamKind::kInt:
      return "int";
    case ParamKind::kDouble:
      return "double";
    case ParamKind::kString:
      return "string";
    case ParamKind::kDoubleList:
      return "list of double";
    case ParamKind::kStringList:
      return "list of string";
  }
  return "?";
}

namespace {
std::string number_text(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  // Keep doubles recognisable as doubles in YAML ("1" would read back as an int).
  if (std::isfinite(v) && s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}
/// Shortest text of a number for messages ("2", "0.35").
std::string plain_number(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

std::string param_value_text(const ParamValue& value) {
  struct Visitor {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return number_text(d); }
    std::string operator()(const std::string& s) const { return quoted(s); }
    std::string operator()(const std::vector<double>& v) const {
      std::string out = "[";
      for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + number_text(v[i]);
      return out + "]";
    }
    std::string operator()(const std::vector<std::string>& v) const {
      std::string out = "[";
      for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + quoted(v[i]);
      return out + "]";
    }
  };
  return std::visit(Visitor{}, value);
}

std::string check_param_value(const ParamInfo& info, const ParamValue& value) {
  const Constraint& c = info.constraint;
  auto range_text = [&]() {
    std::ostringstream os;
    if (c.min && c.max)
      os << "[" << plain_number(*c.min) << ", " << plain_number(*c.max) << "]";
    else if (c.min)
      os << ">= " << plain_number(*c.min);
    else
      os << "<= " << plain_number(*c.max);
    return os.str();
  };
  auto check_number = [&](double v) -> std::string {
    if (!std::isfinite(v)) return "must be a finite number";
    if ((c.min && v < *c.min) || (c.max && v > *c.max))
      return "is " + plain_number(v) + ", outside the allowed range " + range_text();
    return "";
  };
  auto check_size = [&](size_t n, const char* what) -> std::string {
    if (c.min_size && n < *c.min_size) {
      if (*c.min_size == 1) return std::string("must not be empty");
      return std::string("must have at least ") + std::to_string(*c.min_size) + " " + what;
    }
    if (c.max_size && n > *c.max_size)
      return std::string("must have at most ") + std::to_string(*c.max_size) + " " + what;
    return "";
  };
  switch (info.kind) {
    case ParamKind::kBool:
      return "";
    case ParamKind::kInt:
      return check_number(static_cast<double>(std::get<int64_t>(value)));
    case ParamKind::kDouble:
      return check_number(std::get<double>(value));
    case ParamKind::kString: {
      const auto& s = std::get<std::string>(value);
      if (auto e = check_size(s.size(), "characters"); !e.empty()) return e;
      if (!c.one_of.empty()) {
        for (const auto& allowed : c.one_of)
          if (allowed == s) return "";
        std::string list;
        for (const auto& allowed : c.one_of) list += (list.empty() ? "" : ", ") + allowed;
        return "is '" + s + "', not one of: " + list;
      }
      return "";
    }
    case ParamKind::kDoubleList: {
      const auto& v = std::get<std::vector<double>>(value);
      if (auto e = check_size(v.size(), "elements"); !e.empty()) return e;
      for (size_t i = 0; i < v.size(); ++i)
        if (auto e = check_number(v[i]); !e.empty())
          return "element " + std::to_string(i) + " " + e;
      return "";
    }
    case ParamKind::kStringList: {
      const auto& v = std::get<std::vector<std::string>>(value);
      return check_size(v.size(), "elements");
    }
  }
  return "";
}

}  // namespace affordflow
