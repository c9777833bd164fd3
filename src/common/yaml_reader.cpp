// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "common/detail/yaml_reader.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace truckmpc::detail {

namespace {
std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}
}  // namespace

YamlMap::YamlMap(const YAML::Node& node, std::string path, std::string file)
    : node_(node), path_(std::move(path)), file_(std::move(file)) {
  if (!node_.IsMap()) {
    throw std::invalid_argument(file_ + ": '" + (path_.empty() ? std::string("<root>") : path_) +
                                "' must be a mapping of key: value");
  }
}

std::string YamlMap::where(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void YamlMap::fail(const std::string& key, const std::string& what) const {
  throw std::invalid_argument(file_ + ": field '" + where(key) + "' " + what);
}

bool YamlMap::has(const std::string& key) const {
  return static_cast<bool>(node_[key]);
}

YAML::Node YamlMap::get(const std::string& key) {
  used_.insert(key);
  return node_[key];
}

double YamlMap::number(const std::string& key, double lo, double hi) {
  YAML::Node n = get(key);
  if (!n) fail(key, "is missing (a number in [" + fmt(lo) + ", " + fmt(hi) + "] is required)");
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) {
    fail(key, "must be a number, got '" +
                  (n.IsScalar() ? n.Scalar() : std::string("<non-scalar>")) + "'");
  }
  if (!std::isfinite(v)) fail(key, "must be finite, got " + n.Scalar());
  if (v < lo || v > hi) {
    fail(key, "= " + fmt(v) + " is out of range; allowed [" + fmt(lo) + ", " + fmt(hi) + "]");
  }
  return v;
}

double YamlMap::number(const std::string& key, double lo, double hi, double fallback) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  return number(key, lo, hi);
}

long YamlMap::integer(const std::string& key, long lo, long hi) {
  YAML::Node n = get(key);
  if (!n)
    fail(key, "is missing (an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                  "] is required)");
  long v = 0;
  if (!n.IsScalar() || !YAML::convert<long>::decode(n, v)) {
    fail(key, "must be an integer, got '" +
                  (n.IsScalar() ? n.Scalar() : std::string("<non-scalar>")) + "'");
  }
  if (v < lo || v > hi) {
    fail(key, "= " + std::to_string(v) + " is out of range; allowed [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
  }
  return v;
}

long YamlMap::integer(const std::string& key, long lo, long hi, long fallback) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  return integer(key, lo, hi);
}

bool YamlMap::boolean(const std::string& key, bool fallback) {
  YAML::Node n = get(key);
  if (!n) return fallback;
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) fail(key, "must be true or false");
  return v;
}

std::string YamlMap::string(const std::string& key) {
  YAML::Node n = get(key);
  if (!n) fail(key, "is missing (a string is required)");
  if (!n.IsScalar()) fail(key, "must be a string");
  return n.Scalar();
}

std::string YamlMap::string(const std::string& key, const std::string& fallback) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  return string(key);
}

std::string YamlMap::choice(const std::string& key, const std::vector<std::string>& allowed,
                            const std::string& fallback) {
  std::string v = string(key, fallback);
  for (const auto& a : allowed) {
    if (a == v) return v;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "= '" + v + "' is not allowed; allowed: " + list);
}

std::vector<double> YamlMap::numbers(const std::string& key, double lo, double hi,
                                     std::size_t min_size) {
  YAML::Node n = get(key);
  if (!n) fail(key, "is missing (a list of numbers is required)");
  if (!n.IsSequence()) fail(key, "must be a list of numbers");
  if (n.size() < min_size) fail(key, "must have at least " + std::to_string(min_size) + " entries");
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    double v = 0.0;
    const std::string item = key + "[" + std::to_string(i) + "]";
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v)) fail(item, "must be a number");
    if (!std::isfinite(v)) fail(item, "must be finite");
    if (v < lo || v > hi) {
      fail(item, "= " + fmt(v) + " is out of range; allowed [" + fmt(lo) + ", " + fmt(hi) + "]");
    }
    out.push_back(v);
  }
  return out;
}

std::optional<std::vector<double>> YamlMap::optionalNumbers(const std::string& key, double lo,
                                                            double hi, std::size_t size) {
  if (!has(key)) {
    used_.insert(key);
    return std::nullopt;
  }
  auto v = numbers(key, lo, hi, size);
  if (v.size() != size) fail(key, "must have exactly " + std::to_string(size) + " entries");
  return v;
}

YamlMap YamlMap::map(const std::string& key) {
  YAML::Node n = get(key);
  if (!n) fail(key, "is missing (a mapping is required)");
  return YamlMap(n, where(key), file_);
}

std::optional<YamlMap> YamlMap::optionalMap(const std::string& key) {
  if (!has(key)) {
    used_.insert(key);
    return std::nullopt;
  }
  return map(key);
}

std::vector<YamlMap> YamlMap::maps(const std::string& key) {
  YAML::Node n = get(key);
  std::vector<YamlMap> out;
  if (!n) return out;
  if (!n.IsSequence()) fail(key, "must be a list of mappings");
  for (std::size_t i = 0; i < n.size(); ++i) {
    out.emplace_back(n[i], where(key) + "[" + std::to_string(i) + "]", file_);
  }
  return out;
}

void YamlMap::finish() const {
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string k = it->first.as<std::string>();
    if (!used_.count(k)) {
      throw std::invalid_argument(file_ + ": unknown field '" + where(k) + "'");
    }
  }
}

YAML::Node loadYamlFile(const std::string& file) {
  try {
    return YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw std::invalid_argument(file + ": cannot open file");
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(file + ": YAML syntax error: " + e.what());
  }
}

}  // namespace truckmpc::detail
