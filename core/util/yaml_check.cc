#include "core/util/yaml_check.h"

#include <yaml.h>

#include <fstream>
#include <sstream>
#include <vector>

#include <fmt/core.h>

#include "core/util/error.h"

namespace tubescope {
namespace {

constexpr int kMaxDepth = 32;

// Owns a libyaml parser.
class Parser {
 public:
  explicit Parser(const std::string& text) {
    yaml_parser_initialize(&parser_);
    yaml_parser_set_input_string(&parser_, reinterpret_cast<const unsigned char*>(text.data()),
                                 text.size());
  }
  ~Parser() { yaml_parser_delete(&parser_); }
  Parser(const Parser&) = delete;
  Parser& operator=(const Parser&) = delete;
  yaml_parser_t* get() { return &parser_; }

 private:
  yaml_parser_t parser_;
};

// OpenCV's dialect of YAML, as its writer produces it, made YAML for the check (line numbers
// kept): the header "%YAML:1.0" is not a YAML directive (blanked); in flow maps it writes
// "key:[" and "key:{" without the space YAML 1.1 wants; in double-quoted strings it escapes
// an apostrophe as "\'", which YAML does not know.
std::string FromOpenCvDialect(const std::string& text) {
  std::string out = text;
  if (out.rfind("%YAML", 0) == 0) {
    const std::size_t eol = out.find('\n');
    out = eol == std::string::npos ? std::string() : out.substr(eol);
  }
  std::string fixed;
  fixed.reserve(out.size() + out.size() / 16);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const char c = out[i];
    const char next = i + 1 < out.size() ? out[i + 1] : '\0';
    if (c == ':' && (next == '[' || next == '{')) {
      fixed += ": ";
    } else if (c == '\\' && next == '\'') {
      fixed += '\'';
      ++i;
    } else {
      fixed += c;
    }
  }
  return fixed;
}

}  // namespace

void CheckYamlSyntax(const std::string& text_in, const std::filesystem::path& file) {
  const std::string text = FromOpenCvDialect(text_in);
  Parser parser(text);
  // Per open collection: is it a mapping, and is the next node in it a key?
  struct Open {
    bool mapping;
    bool expect_key;
  };
  std::vector<Open> open;
  int documents = 0;
  for (;;) {
    yaml_event_t event;
    if (!yaml_parser_parse(parser.get(), &event)) {
      const yaml_parser_t* p = parser.get();
      const int line = static_cast<int>(p->problem_mark.line) + 1;
      std::string what = p->problem ? p->problem : "not valid YAML";
      if (p->context) what = std::string(p->context) + ": " + what;
      throw InputError(file, line, "not valid YAML: " + what);
    }
    const int line = static_cast<int>(event.start_mark.line) + 1;
    const yaml_event_type_t type = event.type;
    bool is_empty_scalar = false;
    bool has_anchor = false;
    if (type == YAML_SCALAR_EVENT) {
      is_empty_scalar = event.data.scalar.length == 0;
      has_anchor = event.data.scalar.anchor != nullptr;
    } else if (type == YAML_MAPPING_START_EVENT) {
      has_anchor = event.data.mapping_start.anchor != nullptr;
    } else if (type == YAML_SEQUENCE_START_EVENT) {
      has_anchor = event.data.sequence_start.anchor != nullptr;
    }
    yaml_event_delete(&event);
    if (type == YAML_STREAM_END_EVENT) return;
    if (type == YAML_ALIAS_EVENT || has_anchor) {
      throw InputError(file, line, "YAML anchors and aliases (&, *) are not supported here");
    }
    const bool is_node = type == YAML_SCALAR_EVENT || type == YAML_MAPPING_START_EVENT ||
                         type == YAML_SEQUENCE_START_EVENT;
    // Our files are one document, a map at the top (OpenCV hangs on some top-level scalars).
    if (type == YAML_DOCUMENT_START_EVENT && ++documents > 1) {
      throw InputError(file, line, "expected one YAML document, found a second ('---')");
    }
    if (is_node && open.empty() && type != YAML_MAPPING_START_EVENT) {
      throw InputError(file, line, "expected a map of keys at the top of the file");
    }
    if (is_node && !open.empty() && open.back().mapping) {
      if (open.back().expect_key && (type != YAML_SCALAR_EVENT || is_empty_scalar)) {
        throw InputError(file, line, "expected a key name before ':'");
      }
      open.back().expect_key = !open.back().expect_key;
    }
    if (type == YAML_MAPPING_START_EVENT || type == YAML_SEQUENCE_START_EVENT) {
      if (open.size() >= kMaxDepth) {
        throw InputError(file, line, fmt::format("nested deeper than {} levels", kMaxDepth));
      }
      open.push_back({type == YAML_MAPPING_START_EVENT, true});
    } else if (type == YAML_MAPPING_END_EVENT || type == YAML_SEQUENCE_END_EVENT) {
      if (!open.empty()) open.pop_back();
    }
  }
}

std::string ReadCheckedYaml(const std::filesystem::path& file, std::uintmax_t max_bytes) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) throw InputError(file, "", "cannot be read (" + ec.message() + ")");
  if (size > max_bytes) {
    throw InputError(file, "",
                     fmt::format("is {} bytes; a YAML file here is at most {}", size, max_bytes));
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  CheckYamlSyntax(s, file);
  return s;
}

}  // namespace tubescope
