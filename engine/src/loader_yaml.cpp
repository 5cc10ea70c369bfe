// The loader's text and YAML layer: reading a file, the checks on its bytes, the YAML parse,
// source positions, key checks, and the name and number rules every part of a graph file uses.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "affordflow/types/text.h"
#include "loader_internal.h"

namespace affordflow::loader_detail {

namespace fs = std::filesystem;

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

bool valid_name_part(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

bool valid_node_name(const std::string& s) {
  size_t start = 0;
  while (true) {
    size_t slash = s.find('/', start);
    if (!valid_name_part(
            s.substr(start, slash == std::string::npos ? std::string::npos : slash - start)))
      return false;
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
}

namespace {
/// A number of type T, all of the text, an optional leading '+' allowed.
template <class T>
std::optional<T> parse_number(const std::string& s) {
  T v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e || b == e) return std::nullopt;
  return v;
}
}  // namespace

std::optional<double> parse_double(const std::string& s) {
  return parse_number<double>(s);
}

std::optional<int64_t> parse_int(const std::string& s) {
  return parse_number<int64_t>(s);
}

SourceLocation at(const std::string& file, const YAML::Node& n) {
  SourceLocation l{file, 0, 0};
  if (n.IsDefined()) {
    YAML::Mark m = n.Mark();
    if (m.line >= 0) l.line = m.line + 1;
    if (m.column >= 0) l.column = m.column + 1;
  }
  return l;
}

void Loader::error(const SourceLocation& where, std::string code, std::string message,
                   std::string hint) {
  diags_.push_back(Diagnostic{where, std::move(code), std::move(message), std::move(hint)});
}

void Loader::check_keys(const std::string& file, const YAML::Node& map,
                        const std::vector<std::string>& allowed, const std::string& what) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    const YAML::Node key = it->first;  // a copy: it-> yields a temporary proxy
    if (!key.IsScalar()) {
      error(at(file, key), "bad-key", "keys of " + what + " must be plain names");
      continue;
    }
    const std::string k = key.Scalar();
    if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
    std::string near = nearest_name(k, allowed);
    error(at(file, key), "unknown-key", "unknown key '" + k + "' in " + what,
          near.empty() ? "allowed keys: " + join(allowed, ", ") : "did you mean '" + near + "'?");
  }
}

std::optional<std::string> Loader::read_file(const std::string& path, const SourceLocation& ref) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    error(ref, "file-missing", "graph file '" + path + "' does not exist");
    return std::nullopt;
  }
  if (fs::is_directory(path, ec)) {
    error(ref, "file-missing", "'" + path + "' is a directory, not a graph file");
    return std::nullopt;
  }
  auto size = fs::file_size(path, ec);
  if (!ec && size > kMaxGraphFileBytes) {
    error(SourceLocation{path, 0, 0}, "file-too-large",
          "graph file is " + std::to_string(size) + " bytes; the limit is " +
              std::to_string(kMaxGraphFileBytes));
    return std::nullopt;
  }
  if (!fs::is_regular_file(path, ec)) {  // a device or a pipe (/dev/zero) never ends
    error(ref, "file-unreadable", "'" + path + "' is not a regular file");
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error(ref, "file-unreadable", "cannot open graph file '" + path + "'");
    return std::nullopt;
  }
  // Read at most one byte past the limit: the file may have grown since its size was taken.
  std::string text(kMaxGraphFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  return text;
}

bool Loader::check_text(const std::string& text, const std::string& file) {
  if (text.size() > kMaxGraphFileBytes) {
    error(SourceLocation{file, 0, 0}, "file-too-large",
          "graph text is " + std::to_string(text.size()) + " bytes; the limit is " +
              std::to_string(kMaxGraphFileBytes));
    return false;
  }
  int line = 1, col = 1;
  for (unsigned char c : text) {
    if (c == '\n') {
      ++line;
      col = 1;
      continue;
    }
    if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7f) {
      error(SourceLocation{file, line, col}, "binary-data",
            "the file holds a control byte (0x" + std::string(1, "0123456789abcdef"[c >> 4]) +
                std::string(1, "0123456789abcdef"[c & 15]) + "); is it a YAML graph file?");
      return false;
    }
    ++col;
  }
  if (const size_t bad = first_invalid_utf8(text); bad != std::string::npos) {
    const auto line_of =
        1 + std::count(text.begin(), text.begin() + static_cast<ptrdiff_t>(bad), '\n');
    const size_t line_start = bad == 0 ? std::string::npos : text.rfind('\n', bad - 1);
    const size_t column = line_start == std::string::npos ? bad + 1 : bad - line_start;
    const auto byte = static_cast<unsigned char>(text[bad]);
    error(SourceLocation{file, static_cast<int>(line_of), static_cast<int>(column)}, "binary-data",
          "byte 0x" + std::string(1, "0123456789abcdef"[byte >> 4]) +
              std::string(1, "0123456789abcdef"[byte & 15]) +
              " is not UTF-8 text; graph files are UTF-8");
    return false;
  }
  return true;
}

std::optional<YAML::Node> Loader::parse_document(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    SourceLocation where{file, e.mark.line >= 0 ? e.mark.line + 1 : 0,
                         e.mark.column >= 0 ? e.mark.column + 1 : 0};
    error(where, "yaml-syntax", "YAML syntax error: " + e.msg);
    return std::nullopt;
  } catch (const std::exception& e) {
    error(SourceLocation{file, 0, 0}, "yaml-syntax", std::string("YAML error: ") + e.what());
    return std::nullopt;
  }
  if (!root.IsDefined() || root.IsNull()) {
    error(SourceLocation{file, 1, 1}, "empty-graph", "the graph file is empty",
          "a graph needs at least 'nodes:'");
    return std::nullopt;
  }
  if (!root.IsMap()) {
    error(at(file, root), "bad-structure",
          "a graph file must be a YAML map (name, params, "
          "include, nodes, edges)");
    return std::nullopt;
  }
  return root;
}

}  // namespace affordflow::loader_detail
