#include "common/yaml_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <type_traits>

namespace burrow::common {
namespace {

template <typename T>
const char* TypeName() {
  if constexpr (std::is_same_v<T, bool>) {
    return "true or false";
  } else if constexpr (std::is_integral_v<T>) {
    return "an integer";
  } else if constexpr (std::is_floating_point_v<T>) {
    return "a number";
  } else {
    return "a string";
  }
}

std::string Describe(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

// YAML 1.2 core-schema integers: decimal ("010" is ten, not octal as std::stoll base 0 reads it)
// or 0x-prefixed hex. Throws std::invalid_argument / std::out_of_range.
long long ParseYamlInteger(const std::string& text) {
  const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  const std::string digits = hex ? text.substr(2) : text;
  if (hex && !std::all_of(digits.begin(), digits.end(),
                          [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); })) {
    throw std::invalid_argument(text);
  }
  std::size_t used = 0;
  const long long parsed = std::stoll(digits, &used, hex ? 16 : 10);
  if (used != digits.size()) throw std::invalid_argument(text);
  return parsed;
}

template <typename T>
std::string ToText(const T& value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

YamlReader::YamlReader(const YAML::Node& node, std::string file, std::string path)
    : node_(node),
      file_(std::move(file)),
      path_(std::move(path)),
      read_keys_(std::make_shared<std::set<std::string>>()) {}

YamlReader YamlReader::FromFile(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(path + ": expected a mapping at the top level");
  return YamlReader(root, path, "");
}

YamlReader YamlReader::FromString(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(name + ": expected a mapping at the top level");
  return YamlReader(root, name, "");
}

std::string YamlReader::PathOf(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void YamlReader::Fail(const std::string& key, const std::string& message) const {
  throw ConfigError(file_ + ": " + (key.empty() ? path_ : PathOf(key)) + ": " + message);
}

std::string YamlReader::Directory() const {
  const auto slash = file_.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : file_.substr(0, slash);
}

std::string YamlReader::ResolvePath(const std::string& path) const {
  if (path.empty() || path.front() == '/') return path;
  return Directory() + "/" + path;
}

bool YamlReader::Has(const std::string& key) const {
  read_keys_->insert(key);
  return static_cast<bool>(node_[key]);
}

YamlReader::Kind YamlReader::KindOf(const std::string& key) const {
  const YAML::Node value = Lookup(key);
  if (!value || value.IsNull()) return Kind::kMissing;
  if (value.IsScalar()) return Kind::kScalar;
  if (value.IsSequence()) return Kind::kList;
  return Kind::kMap;
}

YAML::Node YamlReader::Lookup(const std::string& key) const {
  read_keys_->insert(key);
  return node_[key];
}

template <typename T>
T YamlReader::Convert(const YAML::Node& value, const std::string& key) const {
  if (!value.IsScalar()) Fail(key, std::string("expected ") + TypeName<T>() + ", got " + Describe(value));
  try {
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      // yaml-cpp parses "1.5" as an int via stream extraction on some versions; be strict.
      const std::string& text = value.Scalar();
      const long long parsed = ParseYamlInteger(text);
      if (parsed < static_cast<long long>(std::numeric_limits<T>::min()) ||
          (parsed > 0 && static_cast<unsigned long long>(parsed) >
                             static_cast<unsigned long long>(std::numeric_limits<T>::max()))) {
        Fail(key, "value " + text + " does not fit the field's integer type");
      }
      return static_cast<T>(parsed);
    } else {
      T result = value.as<T>();
      if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(result)) Fail(key, "expected a finite number, got " + Describe(value));
      }
      return result;
    }
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception&) {
    Fail(key, std::string("expected ") + TypeName<T>() + ", got " + Describe(value));
  }
}

template <typename T>
T YamlReader::Get(const std::string& key) const {
  const YAML::Node value = Lookup(key);
  if (!value) Fail(key, "required key is missing");
  return Convert<T>(value, key);
}

template <typename T>
T YamlReader::Get(const std::string& key, const T& fallback) const {
  const YAML::Node value = Lookup(key);
  if (!value) return fallback;
  return Convert<T>(value, key);
}

template <typename T>
T YamlReader::GetInRange(const std::string& key, T lo, T hi) const {
  const T value = Get<T>(key);
  if (value < lo || value > hi) {
    Fail(key, "value " + ToText(value) + " is out of range [" + ToText(lo) + ", " + ToText(hi) + "]");
  }
  return value;
}

template <typename T>
T YamlReader::GetInRange(const std::string& key, T lo, T hi, const T& fallback) const {
  if (!Has(key)) return fallback;
  return GetInRange<T>(key, lo, hi);
}

template <typename T>
std::vector<T> YamlReader::GetList(const std::string& key, int expected_size) const {
  const YAML::Node value = Lookup(key);
  if (!value) Fail(key, "required key is missing");
  if (!value.IsSequence()) Fail(key, std::string("expected a list, got ") + Describe(value));
  if (expected_size >= 0 && static_cast<int>(value.size()) != expected_size) {
    Fail(key, "expected " + std::to_string(expected_size) + " values, got " + std::to_string(value.size()));
  }
  std::vector<T> result;
  result.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    result.push_back(Convert<T>(value[i], key + "[" + std::to_string(i) + "]"));
  }
  return result;
}

YamlReader YamlReader::Child(const std::string& key) const {
  const YAML::Node value = Lookup(key);
  if (!value) Fail(key, "required section is missing");
  if (!value.IsMap()) Fail(key, std::string("expected a mapping, got ") + Describe(value));
  return YamlReader(value, file_, PathOf(key));
}

std::vector<YamlReader> YamlReader::ChildList(const std::string& key) const {
  const YAML::Node value = Lookup(key);
  if (!value) Fail(key, "required list is missing");
  if (!value.IsSequence()) Fail(key, std::string("expected a list, got ") + Describe(value));
  std::vector<YamlReader> result;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string item = key + "[" + std::to_string(i) + "]";
    if (!value[i].IsMap()) Fail(item, std::string("expected a mapping, got ") + Describe(value[i]));
    result.push_back(YamlReader(value[i], file_, PathOf(item)));
  }
  return result;
}

std::vector<std::string> YamlReader::Keys() const {
  std::vector<std::string> keys;
  for (const auto& entry : node_) keys.push_back(entry.first.as<std::string>());
  return keys;
}

void YamlReader::RejectUnknownKeys() const {
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    if (read_keys_->count(key) == 0) Fail(key, "unknown key");
  }
}

#define BURROW_YAML_INSTANTIATE(T)                                   \
  template T YamlReader::Get<T>(const std::string&) const;           \
  template T YamlReader::Get<T>(const std::string&, const T&) const; \
  template std::vector<T> YamlReader::GetList<T>(const std::string&, int) const;
#define BURROW_YAML_INSTANTIATE_RANGE(T)                                \
  template T YamlReader::GetInRange<T>(const std::string&, T, T) const; \
  template T YamlReader::GetInRange<T>(const std::string&, T, T, const T&) const;

BURROW_YAML_INSTANTIATE(bool)
BURROW_YAML_INSTANTIATE(int)
BURROW_YAML_INSTANTIATE(int64_t)
BURROW_YAML_INSTANTIATE(uint32_t)
BURROW_YAML_INSTANTIATE(double)
BURROW_YAML_INSTANTIATE(float)
BURROW_YAML_INSTANTIATE(std::string)
BURROW_YAML_INSTANTIATE_RANGE(int)
BURROW_YAML_INSTANTIATE_RANGE(int64_t)
BURROW_YAML_INSTANTIATE_RANGE(uint32_t)
BURROW_YAML_INSTANTIATE_RANGE(double)
BURROW_YAML_INSTANTIATE_RANGE(float)

}  // namespace burrow::common
