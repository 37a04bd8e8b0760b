#include "config/reader.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace hybridsph::config {

std::string number_text(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

/// Line breaks turned into spaces: every message is one line.
std::string one_line(std::string s) {
  std::replace_if(
      s.begin(), s.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return s;
}

/// Scalar text made short and safe for a message.
std::string clip(const std::string& text) {
  std::string s = one_line(text);
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

std::string join(const Names& items, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

std::string either(const Names& items) {
  if (items.size() < 2) return join(items);
  return join(Names(items.begin(), items.end() - 1)) + " or " + items.back();
}

std::string one_of(const Names& items) {
  if (items.size() == 1) return items[0];
  if (items.size() == 2) return items[0] + " or " + items[1];
  return "one of " + join(items);
}

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Optimal string alignment distance (Levenshtein plus adjacent transpositions).
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

}  // namespace

/// " (did you mean 'x'?)" when one candidate is close to `word` (a few edits away, or `word`
/// is the start of it), else "".
std::string did_you_mean(const std::string& word, const Names& candidates) {
  const std::string w = lower(word);
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    std::size_t d = edit_distance(w, lower(c));
    if (w.size() >= 3 && lower(c).rfind(w, 0) == 0) d = 1;  // "wendland" -> "wendland_c2"
    if (d < best_d) best_d = d, best = c;
  }
  std::size_t close = std::clamp<std::size_t>(word.size() / 3, 1, 3);
  return best_d <= close ? " (did you mean '" + best + "'?)" : "";
}

bool is_within(const std::string& path, const std::string& prefix) {
  if (prefix.empty() || path == prefix) return true;
  return path.size() > prefix.size() && path.compare(0, prefix.size(), prefix) == 0 &&
         (path[prefix.size()] == '.' || path[prefix.size()] == '[');
}

int line_of(const YAML::Node& node) {
  YAML::Mark m = node.Mark();
  return m.is_null() ? kNoLine : m.line + 1;
}

/// What a node is, for "got ...": 'abc', the quoted string "1", a list of 3 items, a map.
std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      if (node.Tag() == "!") return "the quoted string \"" + clip(node.Scalar()) + "\"";
      return "'" + clip(node.Scalar()) + "'";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size()) + (node.size() == 1 ? " item" : " items");
    case YAML::NodeType::Map:
      return "a map";
    default:
      return "no value";
  }
}

/// The text of a plain or quoted scalar, if `node` is one.
std::optional<std::string> scalar_text(const YAML::Node& node) {
  if (!node.IsScalar()) return std::nullopt;
  return node.Scalar();
}

namespace {

struct Step {
  std::string key;  ///< map key, or empty for a list index
  std::size_t index = 0;
};

/// "fluid[0].velocity" -> {fluid}, {[0]}, {velocity}. Empty result on a malformed path.
std::vector<Step> parse_key_path(const std::string& path) {
  std::vector<Step> steps;
  std::size_t i = 0;
  auto is_name = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  while (i < path.size()) {
    std::size_t start = i;
    while (i < path.size() && is_name(path[i])) ++i;
    if (i == start) return {};
    steps.push_back({path.substr(start, i - start)});
    while (i < path.size() && path[i] == '[') {
      std::size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) return {};
      std::string digits = path.substr(i + 1, close - i - 1);
      bool digits_only = std::all_of(digits.begin(), digits.end(), [](char c) {
        return std::isdigit(static_cast<unsigned char>(c));
      });
      if (!digits_only || digits.size() > 6) return {};
      steps.push_back({"", std::stoul(digits)});
      i = close + 1;
    }
    if (i < path.size()) {
      if (path[i] != '.' || i + 1 == path.size()) return {};
      ++i;
    }
  }
  return steps;
}

std::string join_path(const std::vector<Step>& steps, std::size_t count) {
  std::string s;
  for (std::size_t i = 0; i < count; ++i) {
    if (steps[i].key.empty()) {
      s.append("[").append(std::to_string(steps[i].index)).append("]");
    } else {
      if (!s.empty()) s.append(".");
      s.append(steps[i].key);
    }
  }
  return s;
}

/// A key --set is about to create, or one given without a value.
bool absent(const YAML::Node& node) {
  return !node.IsDefined() || node.IsNull();
}

}  // namespace

/// Applies "key.path=value" to the tree; returns the normalised key path.
std::string apply_override(YAML::Node& root, const std::string& arg) {
  auto fail = [&](const std::string& key, const std::string& problem, const std::string& expected) {
    std::string location = "--set " + (key.empty() ? clip(arg) : key);
    throw CaseError(key, 0,
                    Reader::format("error", location, key, problem, "expected " + expected));
  };
  std::size_t eq = arg.find('=');
  std::string raw_key = arg.substr(0, eq);
  std::vector<Step> steps = parse_key_path(raw_key);
  if (eq == std::string::npos || steps.empty() || !steps[0].key.size())
    fail(clip(raw_key), "malformed override '" + clip(arg) + "'",
         "key.path=value, e.g. time.end=0.5 or fluid[0].velocity=[1,0]");
  std::string key = join_path(steps, steps.size());
  std::string text = arg.substr(eq + 1);
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    fail(key, "value '" + clip(text) + "' is not valid YAML (" + e.msg + ")",
         "a YAML value such as 0.5, hybrid, [1, 0] or {dx: 0.01}");
  }

  if (absent(root)) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) return key;  // read_case reports the file's top level
  YAML::Node cur;
  cur.reset(root);
  for (std::size_t s = 0; s < steps.size(); ++s) {
    const Step& step = steps[s];
    bool last = s + 1 == steps.size();
    std::string here = join_path(steps, s);  // the node `cur` stands for
    YAML::Node next;
    if (!step.key.empty()) {
      if (absent(cur)) cur = YAML::Node(YAML::NodeType::Map);
      if (!cur.IsMap())
        fail(key, "cannot set it: " + here + " is " + describe(cur) + ", not a map",
             "a key path that follows the case file's maps");
      if (last) {
        cur[step.key] = value;
        break;
      }
      next.reset(cur[step.key]);
    } else {
      if (absent(cur)) cur = YAML::Node(YAML::NodeType::Sequence);
      if (!cur.IsSequence())
        fail(key, "cannot index it: " + here + " is " + describe(cur) + ", not a list",
             "an index only into a list");
      if (step.index > cur.size())
        fail(key,
             "index " + std::to_string(step.index) + " is past the end of " + here + " (" +
                 describe(cur) + ")",
             "an index of at most " + std::to_string(cur.size()) + " (that one appends)");
      if (step.index == cur.size()) cur.push_back(YAML::Node());
      if (last) {
        cur[step.index] = value;
        break;
      }
      next.reset(cur[step.index]);
    }
    cur.reset(next);
  }
  return key;
}

YAML::Node load_document(const std::string& yaml, Reader& reader,
                         const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    std::vector<YAML::Node> docs = YAML::LoadAll(yaml);
    if (docs.size() > 1)
      reader.fail("", "", line_of(docs[1]) == kNoLine ? 0 : line_of(docs[1]),
                  "the file holds " + std::to_string(docs.size()) + " YAML documents",
                  "exactly one document");
    if (!docs.empty()) root = docs[0];
  } catch (const YAML::ParserException& e) {
    throw CaseError("", e.mark.line + 1,
                    Reader::format("error", reader.source() + ":" + std::to_string(e.mark.line + 1),
                                   "", "invalid YAML: " + e.msg,
                                   "expected well-formed YAML (check indentation, brackets, "
                                   "quotes and a space after each ':')"));
  }
  for (const auto& arg : overrides) reader.add_override(apply_override(root, arg));
  return root;
}

}  // namespace hybridsph::config
