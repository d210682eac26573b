#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <sstream>
#include <string>

#include "colav/io/params_yaml.hpp"
#include "colav/io/yaml_reader.hpp"

namespace colav::io {
namespace {

Error malformed(std::string_view source, const YAML::Mark& mark, const std::string& what) {
  return yamlError(source, mark, {}, "malformed YAML: " + what);
}

/// Whether the quoted scalar whose opening quote is at `pos` closes before the end of `text`
/// (yaml-cpp takes a double- or single-quoted text that the file ends inside as whole).
bool quoteCloses(std::string_view text, size_t pos) {
  const char quote = text[pos];
  for (size_t i = pos + 1; i < text.size(); ++i) {
    if (quote == '"' && text[i] == '\\') {
      ++i;  // an escape: the next character is never the closing quote
    } else if (text[i] == quote) {
      if (quote == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
        ++i;  // '' inside single quotes is one quote
      } else {
        return true;
      }
    }
  }
  return false;
}

/// Checks what yaml-cpp does not: every quoted scalar is closed, and nesting stays within
/// kMaxYamlDepth levels. Recursion is bounded by yaml-cpp's own depth guard.
Status check(const YAML::Node& node, std::string_view text, std::string_view source, int depth) {
  const YAML::Mark mark = node.Mark();
  if (depth > kMaxYamlDepth) {
    return malformed(source, mark,
                     "lists and maps nest more than " + std::to_string(kMaxYamlDepth) +
                         " levels deep here");
  }
  switch (node.Type()) {
    case YAML::NodeType::Scalar: {
      const auto pos = static_cast<size_t>(mark.pos);
      if (node.Tag() == "!" && mark.pos >= 0 && pos < text.size() &&
          (text[pos] == '"' || text[pos] == '\'') && !quoteCloses(text, pos)) {
        std::string what = "the text quoted with ";  // appended: GCC 12 warns wrongly on +
        what += text[pos];
        what += " here is not closed before the end of the file";
        return malformed(source, mark, what);
      }
      return {};
    }
    case YAML::NodeType::Sequence:
      for (const auto& item : node) {
        if (Status st = check(item, text, source, depth + 1); !st) return st;
      }
      return {};
    case YAML::NodeType::Map:
      for (const auto& kv : node) {
        if (Status st = check(kv.first, text, source, depth + 1); !st) return st;
        if (Status st = check(kv.second, text, source, depth + 1); !st) return st;
      }
      return {};
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      break;
  }
  return {};
}

/// Whether a line of `text` starts with '---' or '...', the markers between YAML documents.
bool hasDocumentMarker(std::string_view text) {
  for (size_t at = 0; at < text.size();) {
    const std::string_view line = text.substr(at, 3);
    if (line == "---" || line == "...") return true;
    const size_t end = text.find('\n', at);
    if (end == std::string_view::npos) break;
    at = end + 1;
  }
  return false;
}

/// Where a document starts and where its first node is, from yaml-cpp's parser events.
class DocumentMarks : public YAML::EventHandler {
 public:
  YAML::Mark start = YAML::Mark::null_mark();
  YAML::Mark node = YAML::Mark::null_mark();

  void OnDocumentStart(const YAML::Mark& mark) override { start = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { first(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { first(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string&) override {
    first(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    first(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    first(mark);
  }
  void OnMapEnd() override {}

 private:
  void first(const YAML::Mark& mark) {
    if (node.is_null()) node = mark;
  }
};

}  // namespace

Result<YAML::Node> parseYamlDocument(std::string_view text, std::string_view source_name) {
  const std::string owned(text);
  YAML::Node root;
  try {
    root = YAML::Load(owned);
    // YAML::Load reads the first document only; a second one is looked for with the parser
    // (YAML::LoadAll never ends on some malformed input: ',' gives empty documents forever),
    // when there can be one: after a document marker, or when yaml-cpp read nothing.
    std::istringstream in(owned);
    YAML::Parser parser(in);
    DocumentMarks first, second;
    if ((root.IsNull() || hasDocumentMarker(text)) && parser.HandleNextDocument(first) &&
        parser.HandleNextDocument(second)) {
      if (second.start.pos == first.start.pos) {  // no progress: yaml-cpp is stuck
        return malformed(source_name, first.start,
                         "the YAML parser cannot read this (a stray ',' or the like)");
      }
      return malformed(source_name, second.node.is_null() ? second.start : second.node,
                       "a second YAML document (after '---'); a file holds one");
    }
  } catch (const YAML::DeepRecursion& e) {
    return malformed(source_name, e.mark,
                     "lists and maps nest too deeply (more than the " +
                         std::to_string(kMaxYamlDepth) + " levels colav reads)");
  } catch (const YAML::Exception& e) {
    return malformed(source_name, e.mark, e.msg);
  } catch (const std::exception& e) {  // yaml-cpp's own bugs (bad_alloc, ...): never an abort
    return malformed(source_name, YAML::Mark::null_mark(), e.what());
  }
  try {
    if (Status st = check(root, text, source_name, 0); !st) return st.error();
  } catch (const YAML::Exception& e) {
    return malformed(source_name, e.mark, e.msg);
  }
  return root;
}

}  // namespace colav::io
