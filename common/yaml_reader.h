#pragma once
// YamlReader: typed, strict access to one YAML mapping of a config file.
//
// Every error names the file and the full key path ("config/deploy/sim.yaml: dds.domain: expected
// an integer, got 'abc'"), and keys nobody read are errors too (RejectUnknownKeys), so a typo in a
// config never silently falls back to a default. Used at load time only, never in the loop.

#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace burrow::common {

// Thrown by every config and model loader; what() is the whole user-facing message.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class YamlReader {
 public:
  // Parses a file; a missing file or a YAML syntax error is a ConfigError naming the file.
  static YamlReader FromFile(const std::string& path);
  // Parses text; `name` stands in for the file name in messages.
  static YamlReader FromString(const std::string& text, const std::string& name);

  bool Has(const std::string& key) const;
  // What `key` holds, for fields that accept several forms (a scalar or a per-joint mapping).
  enum class Kind { kMissing, kScalar, kList, kMap };
  Kind KindOf(const std::string& key) const;

  // Required scalar; T is bool, int, int64_t, uint32_t, double, float or std::string.
  template <typename T>
  T Get(const std::string& key) const;
  // Optional scalar: `fallback` when the key is absent (a present key must still convert).
  template <typename T>
  T Get(const std::string& key, const T& fallback) const;
  // Required scalar within [lo, hi].
  template <typename T>
  T GetInRange(const std::string& key, T lo, T hi) const;
  // Optional scalar within [lo, hi].
  template <typename T>
  T GetInRange(const std::string& key, T lo, T hi, const T& fallback) const;
  // Optional enum given by name: `names` is a sequence of (name, value) pairs; an unknown name is
  // an error listing the known ones; `fallback` when the key is absent.
  template <typename Enum, typename Names>
  Enum GetEnum(const std::string& key, const Names& names, Enum fallback) const {
    if (!Has(key)) return fallback;
    const std::string value = Get<std::string>(key);
    std::string allowed;
    for (const auto& [name, e] : names) {
      if (value == name) return e;
      allowed += (allowed.empty() ? "" : ", ") + std::string(name);
    }
    Fail(key, "unknown value '" + value + "' (expected one of: " + allowed + ")");
  }
  // Required sequence of scalars; `expected_size` < 0 accepts any length.
  template <typename T>
  std::vector<T> GetList(const std::string& key, int expected_size = -1) const;

  // Required mapping.
  YamlReader Child(const std::string& key) const;
  // Required sequence of mappings.
  std::vector<YamlReader> ChildList(const std::string& key) const;
  // The keys of this mapping, in file order.
  std::vector<std::string> Keys() const;

  // Throws naming the first key of this mapping that no Get/Child/Has call asked for.
  void RejectUnknownKeys() const;
  // Throws a ConfigError for `key` of this mapping ("<file>: <path.key>: <message>").
  [[noreturn]] void Fail(const std::string& key, const std::string& message) const;

  const std::string& file() const { return file_; }
  // Dotted path of `key` inside this mapping, e.g. "safety.max_tilt_rad".
  std::string PathOf(const std::string& key) const;
  // Directory of the file, for resolving relative paths written in it.
  std::string Directory() const;
  // Resolves a path relative to the file's directory (absolute paths pass through).
  std::string ResolvePath(const std::string& path) const;

 private:
  YamlReader(const YAML::Node& node, std::string file, std::string path);
  YAML::Node Lookup(const std::string& key) const;  // marks the key as read
  template <typename T>
  T Convert(const YAML::Node& value, const std::string& key) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;  // dotted path of this mapping, empty at the root
  std::shared_ptr<std::set<std::string>> read_keys_;
};

}  // namespace burrow::common
