// The YAML toolkit every part of the configuration uses: a case file (src/case.cpp) and each
// method's own parameters (src/methods/<name>/) are read through it, so that every message
// names the file, line and key in the same form.
//   Reader - knows the file name and the --set overrides; turns (key, line, problem, expected)
//            into a CaseError or a warning with the location prefix the user needs.
//   Value  - one YAML node with its dotted key path and line; typed getters check it.
//   Map    - a YAML map whose keys are checked against the allowed set before any value is read
//            (so a typo is reported as a typo, not as the missing key it hides).
#pragma once

#include "hybridsph/case.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hybridsph::config {

inline constexpr int kNoLine = -1;  ///< a node built while applying --set: no place in the file
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr const char* kAxes = "xyz";

using Names = std::vector<std::string>;

// --- text helpers --------------------------------------------------------------------------

/// A number as a message shows it (10 significant digits).
std::string number_text(double x);
/// Line breaks turned into spaces: every message is one line.
std::string one_line(std::string s);
/// Scalar text made short and safe for a message.
std::string clip(const std::string& text);
std::string join(const Names& items, const std::string& sep = ", ");
/// "a", "a or b", "one of a, b, c".
std::string one_of(const Names& items);
/// "a", "a or b", "a, b or c".
std::string either(const Names& items);
/// " (did you mean 'x'?)" when one candidate is close to `word` (a few edits away, or `word`
/// is the start of it), else "".
std::string did_you_mean(const std::string& word, const Names& candidates);
/// Whether key path `path` is `prefix` or lies inside it.
bool is_within(const std::string& path, const std::string& prefix);
int line_of(const YAML::Node& node);
/// What a node is, for "got ...": 'abc', the quoted string "1", a list of 3 items, a map.
std::string describe(const YAML::Node& node);
/// The text of a plain or quoted scalar, if `node` is one.
std::optional<std::string> scalar_text(const YAML::Node& node);

// --- numeric ranges --------------------------------------------------------------------------

struct Range {
  double lo = -kInf;
  bool lo_open = false;
  double hi = kInf;
  bool hi_open = false;

  bool contains(double x) const {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  /// "> 0", "in (0, 1]", "" (any).
  std::string bounds() const {
    if (lo == -kInf && hi == kInf) return "";
    if (hi == kInf) return (lo_open ? "> " : ">= ") + number_text(lo);
    if (lo == -kInf) return (hi_open ? "< " : "<= ") + number_text(hi);
    return std::string("in ") + (lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) +
           (hi_open ? ")" : "]");
  }
  std::string text() const { return bounds().empty() ? "a finite number" : "a number " + bounds(); }
};

inline const Range kAnyReal{};
inline Range above(double lo) {
  return {lo, true, kInf, false};
}
inline Range at_least(double lo) {
  return {lo, false, kInf, false};
}
inline Range between(double lo, bool lo_open, double hi, bool hi_open) {
  return {lo, lo_open, hi, hi_open};
}

// --- Reader: location and message formatting -------------------------------------------------

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  const std::string& source() const { return source_; }
  void add_override(const std::string& path) { overrides_.push_back(path); }

  /// "error: LOCATION: KEY: PROBLEM; expected EXPECTED" as a CaseError. `where` is the key
  /// path of the entry at fault (the parent map for a missing key). LOCATION is "--set K" when
  /// override K set `where` or a map around it, or set something inside it and either `inside`
  /// holds or `where` has no line (a map --set created); else "FILE:LINE" ("FILE" with no line).
  [[noreturn]] void fail(const std::string& key, const std::string& where, int line,
                         const std::string& problem, const std::string& expected,
                         bool inside = true) const {
    auto [location, reported] = locate(where, line, inside);
    throw CaseError(key, reported, format("error", location, key, problem, "expected " + expected));
  }

  void warn(const std::string& key, int line, const std::string& problem,
            const std::string& advice) {
    auto location = locate(key, line, true).first;
    warnings_.push_back(format("warning", location, key, problem, advice));
  }

  std::vector<std::string> take_warnings() { return std::move(warnings_); }

  /// Remembers where key path `where` was given, for errors found after parsing.
  void record(const std::string& where, int line) {
    auto [location, reported] = locate(where, line, false);
    locations_[where] = {location, reported};
  }
  std::map<std::string, std::pair<std::string, int>> take_locations() {
    return std::move(locations_);
  }

  static std::string format(const std::string& kind, const std::string& location,
                            const std::string& key, const std::string& problem,
                            const std::string& tail) {
    return one_line(kind + ": " + location + ": " + (key.empty() ? "" : key + ": ") + problem +
                    "; " + tail);
  }

 private:
  std::pair<std::string, int> locate(const std::string& where, int line, bool inside) const {
    for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it)
      if (is_within(where, *it)) return {"--set " + *it, 0};
    if (line == kNoLine || (inside && !where.empty())) {
      for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it)
        if (is_within(*it, where)) return {"--set " + *it, 0};
      if (line == kNoLine) return {source_, 0};
    }
    return {source_ + ":" + std::to_string(line), line};
  }

  std::string source_;
  Names overrides_;  ///< normalised key paths, in the order applied
  std::vector<std::string> warnings_;
  std::map<std::string, std::pair<std::string, int>> locations_;
};

// --- Value: a node with its key path, and typed getters ----------------------------------------

class Value {
 public:
  Value(Reader& reader, YAML::Node node, std::string path, int line)
      : reader_(&reader), node_(std::move(node)), path_(std::move(path)), line_(line) {}

  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  int line() const { return line_; }
  Reader& reader() const { return *reader_; }

  [[noreturn]] void fail(const std::string& problem, const std::string& expected) const {
    reader_->fail(path_, path_, line_, problem, expected);
  }
  [[noreturn]] void wrong_type(const std::string& expected) const {
    fail("got " + describe(node_), expected);
  }
  void warn(const std::string& problem, const std::string& advice) const {
    reader_->warn(path_, line_, problem, advice);
  }

  double number(const Range& range = kAnyReal) const {
    // A quoted scalar is a string even when it reads as a number.
    if (!node_.IsScalar() || node_.Tag() == "!") wrong_type(range.text());
    double x = 0;
    if (!YAML::convert<double>::decode(node_, x) || !std::isfinite(x)) wrong_type(range.text());
    if (!range.contains(x)) fail("got " + clip(node_.Scalar()), range.text());
    return x;
  }

  std::int64_t integer(std::int64_t lo, std::int64_t hi, const std::string& expected) const {
    if (!node_.IsScalar() || node_.Tag() == "!") wrong_type(expected);
    long long i = 0;
    if (!YAML::convert<long long>::decode(node_, i)) {  // 1e6 and 100.0 are whole numbers too
      double x = 0;
      if (!YAML::convert<double>::decode(node_, x) || std::trunc(x) != x || std::abs(x) > 9e15)
        wrong_type(expected);
      i = static_cast<long long>(x);
    }
    if (i < lo || i > hi) fail("got " + clip(node_.Scalar()), expected);
    return i;
  }

  bool boolean() const {
    bool b = false;
    if (!node_.IsScalar() || node_.Tag() == "!" || !YAML::convert<bool>::decode(node_, b))
      wrong_type("true or false");
    return b;
  }

  std::string text(const std::string& expected) const {
    if (!node_.IsScalar()) wrong_type(expected);
    return node_.Scalar();
  }

  /// One of the named options; suggests the nearest one on a typo.
  template <class E>
  E choice(const std::vector<std::pair<std::string, E>>& options,
           const std::string& context = "") const {
    Names names;
    for (const auto& [name, e] : options) names.push_back(name);
    std::string expected = one_of(names) + context;
    if (!node_.IsScalar()) wrong_type(expected);
    for (const auto& [name, e] : options)
      if (node_.Scalar() == name) return e;
    fail("got '" + clip(node_.Scalar()) + "'" + did_you_mean(node_.Scalar(), names), expected);
  }

  /// The elements of a list (any length).
  std::vector<Value> list(const std::string& expected) const {
    if (!node_.IsSequence()) wrong_type(expected);
    std::vector<Value> items;
    for (std::size_t i = 0; i < node_.size(); ++i) {
      YAML::Node item = node_[i];
      items.emplace_back(*reader_, item, path_ + "[" + std::to_string(i) + "]", line_of(item));
    }
    return items;
  }

  /// A list of exactly `dimension` numbers, zero-padded to 3.
  Real3 vector(int dimension, const Range& range = kAnyReal) const {
    std::string expected = "a list of " + std::to_string(dimension) +
                           (dimension == 1 ? " number" : " numbers") + " (one per dimension)";
    if (!node_.IsSequence() || static_cast<int>(node_.size()) != dimension) wrong_type(expected);
    Real3 v{0, 0, 0};
    auto items = list(expected);
    for (int a = 0; a < dimension; ++a) v[a] = items[a].number(range);
    return v;
  }

 private:
  Reader* reader_;
  YAML::Node node_;
  std::string path_;
  int line_;
};

// --- Map: a map node whose keys are checked up front ------------------------------------------

class Map {
 public:
  /// `expected` describes the map for a wrong-type message.
  Map(const Value& self, const std::string& expected) : self_(self) {
    if (!self.node().IsMap()) self.wrong_type(expected);
    for (auto it = self.node().begin(); it != self.node().end(); ++it) {
      int key_line = line_of(it->first);  // kNoLine for a key --set added
      if (!it->first.IsScalar())
        self_.reader().fail(self.path(), self.path(), key_line,
                            "got " + describe(it->first) + " as a key", "a plain key name");
      std::string key = it->first.Scalar();
      Value value(self.reader(), it->second, child_path(key), key_line);
      self.reader().record(value.path(), key_line);
      for (const auto& e : entries_)
        if (e.key == key)
          value.fail("duplicate key (first given on line " + std::to_string(e.value.line()) + ")",
                     "each key at most once");
      entries_.push_back({key, value});
    }
  }

  /// Checks keys against the set allowed for a map with every key optional.
  Map(const Value& self, const Names& allowed)
      : Map(self, "a map with keys among " + join(allowed)) {
    check_keys(allowed);
  }

  /// Unknown key -> error. `context` qualifies "unknown key" (" for method type wcsph"); `hint`
  /// may explain a key that is valid elsewhere, else the nearest allowed key is suggested.
  void check_keys(const Names& allowed, const std::string& context = "",
                  const std::function<std::string(const std::string&)>& hint = nullptr) const {
    for (const auto& e : entries_) {
      if (std::find(allowed.begin(), allowed.end(), e.key) != allowed.end()) continue;
      std::string why = hint ? hint(e.key) : "";
      if (why.empty()) why = did_you_mean(e.key, allowed);
      e.value.fail("unknown key '" + clip(e.key) + "'" + context + why, one_of(allowed));
    }
  }

  std::optional<Value> get(const std::string& key) const {
    for (const auto& e : entries_)
      if (e.key == key) return e.value;
    return std::nullopt;
  }

  /// A required key; when absent the error names the key and the line of this map.
  Value need(const std::string& key, const std::string& expected) const {
    if (auto v = get(key)) return *v;
    self_.reader().fail(child_path(key), self_.path(), self_.line(), "required key is missing",
                        expected, /*inside=*/false);
  }

 private:
  std::string child_path(const std::string& key) const {
    return self_.path().empty() ? key : self_.path() + "." + key;
  }

  struct Entry {
    std::string key;
    Value value;
  };
  Value self_;
  std::vector<Entry> entries_;
};

// --- --set overrides and documents -------------------------------------------------------------

/// Applies "key.path=value" to the tree; returns the normalised key path. Throws CaseError on a
/// malformed override.
std::string apply_override(YAML::Node& root, const std::string& arg);

/// The single YAML document of `yaml` (null when empty), with `overrides` applied and recorded
/// in `reader`. Throws CaseError on invalid YAML or more than one document.
YAML::Node load_document(const std::string& yaml, Reader& reader,
                         const std::vector<std::string>& overrides);

}  // namespace hybridsph::config
